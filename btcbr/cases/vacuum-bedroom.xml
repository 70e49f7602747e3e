<?xml version="1.0" encoding="UTF-8"?>
<!-- Vacuum the bedroom: the bedroom door is closed at the start, so it is opened first. Coverage is checked and vacuuming resumed once if incomplete. -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="vacuum-bedroom">
  <CTASKCATEGORY>vacuum</CTASKCATEGORY>
  <CHANDLINGOBJECT>floor</CHANDLINGOBJECT>
  <OBJECTSTATE></OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>bedroom</LOCATION>
    <USER>user</USER>
    <TIME>10:00</TIME>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Vacuum the bedroom floor and go back to the dock</DESCRIPTION>
  </METADATA>
  <NUMST>6</NUMST>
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
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="3.1" NAME="CheckDoorState" VALUE=""/>
    <ATOMICACTION ID="3.2" NAME="FaceToward" VALUE=""/>
    <ATOMICACTION ID="3.3" NAME="OpenDoor" VALUE=""/>
    <RECOVERY STEP="3.3" TRIGGER="FAILURE" RETRYFROM="3.2" MAXATTEMPTS="2"/>
  </SUBTASK>
  <SUBTASK ID="4" NAME="Move_to_location">
    <TARGET>bedroom</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="4.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="4.2" NAME="Navigation" VALUE=""/>
    <RECOVERY STEP="4.2" TRIGGER="FAILURE" RETRYFROM="4.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="5" NAME="Vacuum_area">
    <TARGET>bedroom</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="5.1" NAME="DetectObstacle" VALUE=""/>
    <ATOMICACTION ID="5.2" NAME="VacuumArea" VALUE=""/>
    <ATOMICACTION ID="5.3" NAME="CheckFloorClean" VALUE=""/>
    <RECOVERY STEP="5.3" TRIGGER="FAILURE" RETRYFROM="5.2" MAXATTEMPTS="2"/>
  </SUBTASK>
  <SUBTASK ID="6" NAME="Dock">
    <TARGET>dock</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="6.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="6.2" NAME="Navigation" VALUE=""/>
    <ATOMICACTION ID="6.3" NAME="Dock" VALUE=""/>
    <RECOVERY STEP="6.2" TRIGGER="FAILURE" RETRYFROM="6.1" MAXATTEMPTS="3"/>
  </SUBTASK>
</CASE>
