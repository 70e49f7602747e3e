<?xml version="1.0" encoding="UTF-8"?>
<!-- Throw an empty can into the wastebasket (the paper's second example task). On a miss the can lies on the floor: find, take and throw it again. -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="throw-can">
  <CTASKCATEGORY>throw</CTASKCATEGORY>
  <CHANDLINGOBJECT>can</CHANDLINGOBJECT>
  <OBJECTSTATE>empty</OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>living_room</LOCATION>
    <USER>user</USER>
    <TIME></TIME>
    <CONSTRAINT NAME="dispose">wastebasket</CONSTRAINT>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Pick up the empty can from the coffee table and throw it into the wastebasket</DESCRIPTION>
  </METADATA>
  <NUMST>6</NUMST>
  <SUBTASK ID="1" NAME="Get_command">
    <TARGET>user</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>1</NUMAT>
    <ATOMICACTION ID="1.1" NAME="GetVoiceCommandFromUser" VALUE=""/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Find_object">
    <TARGET>living_room</TARGET>
    <SHOBJECT>can</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="2.1" NAME="FindLocationFromKB" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="FindLocationFromVision" VALUE="far"/>
  </SUBTASK>
  <SUBTASK ID="3" NAME="Move_to_location">
    <TARGET>can</TARGET>
    <SHOBJECT>can</SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="3.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="3.2" NAME="Navigation" VALUE=""/>
    <ATOMICACTION ID="3.3" NAME="FindLocationFromVision" VALUE="near"/>
    <RECOVERY STEP="3.3" TRIGGER="FAILURE" RETRYFROM="3.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="4" NAME="Grasp_object">
    <TARGET>can</TARGET>
    <SHOBJECT>can</SHOBJECT>
    <NUMAT>4</NUMAT>
    <ATOMICACTION ID="4.1" NAME="CalculateGraspType" VALUE=""/>
    <ATOMICACTION ID="4.2" NAME="InvokeArmMotionPlanner" VALUE=""/>
    <ATOMICACTION ID="4.3" NAME="PreshapeGripper" VALUE=""/>
    <ATOMICACTION ID="4.4" NAME="GraspCylinder" VALUE=""/>
    <RECOVERY STEP="4.3" TRIGGER="FAILURE" RETRYFROM="4.2" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="5" NAME="Move_to_location">
    <TARGET>wastebasket</TARGET>
    <SHOBJECT>can</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="5.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="5.2" NAME="Navigation" VALUE=""/>
    <RECOVERY STEP="5.2" TRIGGER="FAILURE" RETRYFROM="5.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="6" NAME="Throw_object">
    <TARGET>wastebasket</TARGET>
    <SHOBJECT>can</SHOBJECT>
    <NUMAT>4</NUMAT>
    <ATOMICACTION ID="6.1" NAME="FaceToward" VALUE=""/>
    <ATOMICACTION ID="6.2" NAME="MoveArm" VALUE="ready"/>
    <ATOMICACTION ID="6.3" NAME="ThrowObject" VALUE=""/>
    <ATOMICACTION ID="6.4" NAME="MoveArm" VALUE="stow"/>
  </SUBTASK>
  <RECOVERY STEP="6" TRIGGER="FAILURE" REASON="missed" RETRYFROM="2" MAXATTEMPTS="2"/>
</CASE>
