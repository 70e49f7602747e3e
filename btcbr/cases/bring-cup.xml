<?xml version="1.0" encoding="UTF-8"?>
<!-- Bring a cup. ALTERNATIVE example: if the cup is not visible from afar, plan a path to the counter, drive there and look in the near field instead (a straight drive toward the counter meets the kitchen wall). -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="bring-cup">
  <CTASKCATEGORY>bring</CTASKCATEGORY>
  <CHANDLINGOBJECT>cup</CHANDLINGOBJECT>
  <OBJECTSTATE>empty</OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>kitchen</LOCATION>
    <USER>user</USER>
    <TIME></TIME>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Fetch the empty cup from the counter and hand it to the user</DESCRIPTION>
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
    <SHOBJECT>cup</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="2.1" NAME="FindLocationFromKB" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="FindLocationFromVision" VALUE="far"/>
  </SUBTASK>
  <SUBTASK ID="3" NAME="Move_to_location">
    <TARGET>cup</TARGET>
    <SHOBJECT>cup</SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="3.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="3.2" NAME="Navigation" VALUE=""/>
    <ATOMICACTION ID="3.3" NAME="FindLocationFromVision" VALUE="near"/>
    <RECOVERY STEP="3.3" TRIGGER="FAILURE" RETRYFROM="3.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="4" NAME="Grasp_object">
    <TARGET>cup</TARGET>
    <SHOBJECT>cup</SHOBJECT>
    <NUMAT>5</NUMAT>
    <ATOMICACTION ID="4.1" NAME="CalculateGraspType" VALUE=""/>
    <ATOMICACTION ID="4.2" NAME="InvokeArmMotionPlanner" VALUE=""/>
    <ATOMICACTION ID="4.3" NAME="PreshapeGripper" VALUE=""/>
    <ATOMICACTION ID="4.4" NAME="GraspCylinder" VALUE=""/>
    <ATOMICACTION ID="4.5" NAME="VerifyGrasp" VALUE=""/>
    <RECOVERY STEP="4.3" TRIGGER="FAILURE" RETRYFROM="4.2" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="5" NAME="Move_to_location">
    <TARGET>user</TARGET>
    <SHOBJECT>cup</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="5.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="5.2" NAME="Navigation" VALUE=""/>
    <RECOVERY STEP="5.2" TRIGGER="FAILURE" RETRYFROM="5.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="6" NAME="Handover_object">
    <TARGET>user</TARGET>
    <SHOBJECT>cup</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="6.1" NAME="ConsultUserProfile" VALUE="user"/>
    <ATOMICACTION ID="6.2" NAME="HandOver" VALUE=""/>
  </SUBTASK>
  <RECOVERY STEP="4" TRIGGER="FAILURE" REASON="slipped" RETRYFROM="3" MAXATTEMPTS="2"/>
  <RECOVERY STEP="2" TRIGGER="FAILURE" REASON="not_visible">
    <ALTERNATIVE ID="2a" NAME="Find_object">
      <TARGET>counter</TARGET>
      <SHOBJECT>cup</SHOBJECT>
      <NUMAT>3</NUMAT>
      <ATOMICACTION ID="2a.1" NAME="InvokePathPlanner" VALUE="counter"/>
      <ATOMICACTION ID="2a.2" NAME="Navigation" VALUE="counter"/>
      <ATOMICACTION ID="2a.3" NAME="FindLocationFromVision" VALUE="near"/>
    </ALTERNATIVE>
  </RECOVERY>
</CASE>
