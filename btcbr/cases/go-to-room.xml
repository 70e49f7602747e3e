<?xml version="1.0" encoding="UTF-8"?>
<!-- Go to a room ("go to the kitchen"; "come here": to the user, retargeted by the task model). -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="go-to-room">
  <CTASKCATEGORY>go</CTASKCATEGORY>
  <CHANDLINGOBJECT></CHANDLINGOBJECT>
  <OBJECTSTATE></OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>living_room</LOCATION>
    <USER>user</USER>
    <TIME></TIME>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-24T00:00:00Z">
    <DESCRIPTION>Drive to a room</DESCRIPTION>
  </METADATA>
  <NUMST>2</NUMST>
  <SUBTASK ID="1" NAME="Get_command">
    <TARGET>user</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>1</NUMAT>
    <ATOMICACTION ID="1.1" NAME="GetVoiceCommandFromUser" VALUE=""/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Move_to_location">
    <TARGET>living_room</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="2.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="Navigation" VALUE=""/>
    <RECOVERY STEP="2.1" TRIGGER="FAILURE" RETRYFROM="2.1" MAXATTEMPTS="3"/>
  </SUBTASK>
</CASE>
