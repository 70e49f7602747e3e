<?xml version="1.0" encoding="UTF-8"?>
<!-- Push the box by 0.5 m. -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="push-box">
  <CTASKCATEGORY>push</CTASKCATEGORY>
  <CHANDLINGOBJECT>box</CHANDLINGOBJECT>
  <OBJECTSTATE></OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>living_room</LOCATION>
    <USER>user</USER>
    <TIME></TIME>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Go to the box on the living room floor and push it half a metre</DESCRIPTION>
  </METADATA>
  <NUMST>4</NUMST>
  <SUBTASK ID="1" NAME="Get_command">
    <TARGET>user</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>1</NUMAT>
    <ATOMICACTION ID="1.1" NAME="GetVoiceCommandFromUser" VALUE=""/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Find_object">
    <TARGET>living_room</TARGET>
    <SHOBJECT>box</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="2.1" NAME="FindLocationFromKB" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="FindLocationFromVision" VALUE="far"/>
  </SUBTASK>
  <SUBTASK ID="3" NAME="Move_to_location">
    <TARGET>box</TARGET>
    <SHOBJECT>box</SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="3.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="3.2" NAME="Navigation" VALUE=""/>
    <ATOMICACTION ID="3.3" NAME="FindLocationFromVision" VALUE="near"/>
    <RECOVERY STEP="3.3" TRIGGER="FAILURE" RETRYFROM="3.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="4" NAME="Push_object">
    <TARGET>box</TARGET>
    <SHOBJECT>box</SHOBJECT>
    <NUMAT>4</NUMAT>
    <ATOMICACTION ID="4.1" NAME="FaceToward" VALUE=""/>
    <ATOMICACTION ID="4.2" NAME="MoveArm" VALUE="ready"/>
    <ATOMICACTION ID="4.3" NAME="PushObject" VALUE="0.5"/>
    <ATOMICACTION ID="4.4" NAME="MoveArm" VALUE="stow"/>
    <RECOVERY STEP="4.3" TRIGGER="FAILURE" REASON="blocked" RETRYFROM="4.2" MAXATTEMPTS="2"/>
  </SUBTASK>
</CASE>
