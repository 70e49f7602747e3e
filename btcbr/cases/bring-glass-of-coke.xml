<?xml version="1.0" encoding="UTF-8"?>
<!-- Fig. 2 of the paper: "Bring me a coke", served in a glass. Six sub-tasks, dashed recovery edges. -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="bring-glass-of-coke">
  <CTASKCATEGORY>bring</CTASKCATEGORY>
  <CHANDLINGOBJECT>coke</CHANDLINGOBJECT>
  <OBJECTSTATE>liquid</OBJECTSTATE>
  <CONTAINER>glass</CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>kitchen</LOCATION>
    <USER>user</USER>
    <TIME>18:00</TIME>
    <CONSTRAINT NAME="carry">upright</CONSTRAINT>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Fetch a glass of coke from the kitchen and hand it to the user</DESCRIPTION>
  </METADATA>
  <NUMST>6</NUMST>
  <SUBTASK ID="1" NAME="Get_command">
    <TARGET>user</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>1</NUMAT>
    <ATOMICACTION ID="1.1" NAME="GetVoiceCommandFromUser" VALUE=""/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Find_object">
    <TARGET>kitchen</TARGET>
    <SHOBJECT>coke</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="2.1" NAME="FindLocationFromKB" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="FindLocationFromVision" VALUE="far"/>
  </SUBTASK>
  <SUBTASK ID="3" NAME="Move_to_location">
    <TARGET>coke</TARGET>
    <SHOBJECT>coke</SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="3.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="3.2" NAME="Navigation" VALUE=""/>
    <ATOMICACTION ID="3.3" NAME="FindLocationFromVision" VALUE="near"/>
    <RECOVERY STEP="3.3" TRIGGER="FAILURE" RETRYFROM="3.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="4" NAME="Grasp_object">
    <TARGET>coke</TARGET>
    <SHOBJECT>coke</SHOBJECT>
    <NUMAT>5</NUMAT>
    <ATOMICACTION ID="4.1" NAME="CalculateGraspType" VALUE=""/>
    <ATOMICACTION ID="4.2" NAME="IntrospectCapabilities" VALUE="grippers"/>
    <ATOMICACTION ID="4.3" NAME="InvokeArmMotionPlanner" VALUE=""/>
    <ATOMICACTION ID="4.4" NAME="PreshapeGripper" VALUE=""/>
    <ATOMICACTION ID="4.5" NAME="GraspCylinder" VALUE=""/>
    <RECOVERY STEP="4.4" TRIGGER="FAILURE" RETRYFROM="4.3" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="5" NAME="Move_to_location">
    <TARGET>user</TARGET>
    <SHOBJECT>coke</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="5.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="5.2" NAME="Navigation" VALUE=""/>
    <RECOVERY STEP="5.2" TRIGGER="FAILURE" RETRYFROM="5.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="6" NAME="Handover_object">
    <TARGET>user</TARGET>
    <SHOBJECT>coke</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="6.1" NAME="ConsultUserProfile" VALUE="user"/>
    <ATOMICACTION ID="6.2" NAME="HandOver" VALUE=""/>
  </SUBTASK>
</CASE>
