<?xml version="1.0" encoding="UTF-8"?>
<!-- Bring a cup of tea: like Fig. 2, but hot, so the arm carries it upright and the grasp is checked for stability. -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="bring-cup-of-tea">
  <CTASKCATEGORY>bring</CTASKCATEGORY>
  <CHANDLINGOBJECT>tea</CHANDLINGOBJECT>
  <OBJECTSTATE>hot</OBJECTSTATE>
  <CONTAINER>cup</CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>kitchen</LOCATION>
    <USER>user</USER>
    <TIME>16:00</TIME>
    <CONSTRAINT NAME="carry">upright</CONSTRAINT>
    <CONSTRAINT NAME="temperature">hot</CONSTRAINT>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Fetch the cup of hot tea from the counter and hand it to the user</DESCRIPTION>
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
    <SHOBJECT>tea</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="2.1" NAME="FindLocationFromKB" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="FindLocationFromVision" VALUE="far"/>
  </SUBTASK>
  <SUBTASK ID="3" NAME="Move_to_location">
    <TARGET>tea</TARGET>
    <SHOBJECT>tea</SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="3.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="3.2" NAME="Navigation" VALUE=""/>
    <ATOMICACTION ID="3.3" NAME="FindLocationFromVision" VALUE="near"/>
    <RECOVERY STEP="3.3" TRIGGER="FAILURE" RETRYFROM="3.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="4" NAME="Grasp_object">
    <TARGET>tea</TARGET>
    <SHOBJECT>tea</SHOBJECT>
    <NUMAT>5</NUMAT>
    <ATOMICACTION ID="4.1" NAME="CalculateGraspType" VALUE=""/>
    <ATOMICACTION ID="4.2" NAME="InvokeArmMotionPlanner" VALUE=""/>
    <ATOMICACTION ID="4.3" NAME="PreshapeGripper" VALUE=""/>
    <ATOMICACTION ID="4.4" NAME="GraspCylinder" VALUE=""/>
    <ATOMICACTION ID="4.5" NAME="CheckStability" VALUE=""/>
    <RECOVERY STEP="4.3" TRIGGER="FAILURE" RETRYFROM="4.2" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="5" NAME="Move_to_location">
    <TARGET>user</TARGET>
    <SHOBJECT>tea</SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="5.1" NAME="MoveArm" VALUE="carry"/>
    <ATOMICACTION ID="5.2" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="5.3" NAME="Navigation" VALUE=""/>
    <RECOVERY STEP="5.3" TRIGGER="FAILURE" RETRYFROM="5.2" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="6" NAME="Handover_object">
    <TARGET>user</TARGET>
    <SHOBJECT>tea</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="6.1" NAME="ConsultUserProfile" VALUE="user"/>
    <ATOMICACTION ID="6.2" NAME="HandOver" VALUE=""/>
  </SUBTASK>
</CASE>
