<?xml version="1.0" encoding="UTF-8"?>
<!-- Go back to the dock and charge; the way there is planned again when none is found. -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="go-to-dock">
  <CTASKCATEGORY>dock</CTASKCATEGORY>
  <CHANDLINGOBJECT></CHANDLINGOBJECT>
  <OBJECTSTATE></OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION></LOCATION>
    <USER>user</USER>
    <TIME></TIME>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-24T00:00:00Z">
    <DESCRIPTION>Drive back to the docking station and charge</DESCRIPTION>
  </METADATA>
  <NUMST>2</NUMST>
  <SUBTASK ID="1" NAME="Get_command">
    <TARGET>user</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>1</NUMAT>
    <ATOMICACTION ID="1.1" NAME="GetVoiceCommandFromUser" VALUE=""/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Dock">
    <TARGET>dock</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="2.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="Navigation" VALUE=""/>
    <ATOMICACTION ID="2.3" NAME="Dock" VALUE=""/>
    <RECOVERY STEP="2.1" TRIGGER="FAILURE" RETRYFROM="2.1" MAXATTEMPTS="3"/>
  </SUBTASK>
</CASE>
