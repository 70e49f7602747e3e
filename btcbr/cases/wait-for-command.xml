<?xml version="1.0" encoding="UTF-8"?>
<!-- Wait for a command: idle at the dock, listen for a call, then ask and listen. -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="wait-for-command">
  <CTASKCATEGORY>wait</CTASKCATEGORY>
  <CHANDLINGOBJECT></CHANDLINGOBJECT>
  <OBJECTSTATE></OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>hallway</LOCATION>
    <USER>user</USER>
    <TIME></TIME>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Wait at the dock until the user gives a command</DESCRIPTION>
  </METADATA>
  <NUMST>2</NUMST>
  <SUBTASK ID="1" NAME="Wait">
    <TARGET>dock</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="1.1" NAME="Wait" VALUE="2"/>
    <ATOMICACTION ID="1.2" NAME="DetectSound" VALUE="call"/>
    <RECOVERY STEP="1.2" TRIGGER="FAILURE" RETRYFROM="1.1" MAXATTEMPTS="5"/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Get_command">
    <TARGET>user</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="2.1" NAME="FaceToward" VALUE="user"/>
    <ATOMICACTION ID="2.2" NAME="PromptToUserVoice" VALUE="I am ready for your command"/>
    <ATOMICACTION ID="2.3" NAME="GetVoiceCommandFromUser" VALUE=""/>
    <RECOVERY STEP="2.3" TRIGGER="FAILURE" RETRYFROM="2.2" MAXATTEMPTS="3"/>
  </SUBTASK>
</CASE>
