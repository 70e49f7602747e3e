<?xml version="1.0" encoding="UTF-8"?>
<!-- Open the bedroom door; the handle is retried once. -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="open-bedroom-door">
  <CTASKCATEGORY>open</CTASKCATEGORY>
  <CHANDLINGOBJECT>door</CHANDLINGOBJECT>
  <OBJECTSTATE></OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>bedroom</LOCATION>
    <USER>user</USER>
    <TIME></TIME>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Go to the bedroom door and open it</DESCRIPTION>
  </METADATA>
  <NUMST>3</NUMST>
  <SUBTASK ID="1" NAME="Get_command">
    <TARGET>user</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>1</NUMAT>
    <ATOMICACTION ID="1.1" NAME="GetVoiceCommandFromUser" VALUE=""/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Move_to_location">
    <TARGET>bedroom_door</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="2.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="Navigation" VALUE=""/>
    <RECOVERY STEP="2.2" TRIGGER="FAILURE" RETRYFROM="2.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="3" NAME="Open_door">
    <TARGET>bedroom_door</TARGET>
    <SHOBJECT>bedroom_door</SHOBJECT>
    <NUMAT>4</NUMAT>
    <ATOMICACTION ID="3.1" NAME="CheckDoorState" VALUE=""/>
    <ATOMICACTION ID="3.2" NAME="FaceToward" VALUE=""/>
    <ATOMICACTION ID="3.3" NAME="OpenDoor" VALUE=""/>
    <ATOMICACTION ID="3.4" NAME="CheckDoorState" VALUE=""/>
    <RECOVERY STEP="3.3" TRIGGER="FAILURE" RETRYFROM="3.2" MAXATTEMPTS="2"/>
  </SUBTASK>
</CASE>
