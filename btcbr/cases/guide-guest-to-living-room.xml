<?xml version="1.0" encoding="UTF-8"?>
<!-- Guide the guest to the living room. If the guest stops following, find them again and start over (a case-level retry across sub-tasks). -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="guide-guest-to-living-room">
  <CTASKCATEGORY>guide</CTASKCATEGORY>
  <CHANDLINGOBJECT>guest</CHANDLINGOBJECT>
  <OBJECTSTATE></OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>living_room</LOCATION>
    <USER>guest</USER>
    <TIME></TIME>
    <CONSTRAINT NAME="pace">slow</CONSTRAINT>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Find the guest in the hallway and lead them to the living room</DESCRIPTION>
  </METADATA>
  <NUMST>4</NUMST>
  <SUBTASK ID="1" NAME="Get_command">
    <TARGET>user</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>1</NUMAT>
    <ATOMICACTION ID="1.1" NAME="GetVoiceCommandFromUser" VALUE=""/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Find_person">
    <TARGET>hallway</TARGET>
    <SHOBJECT>guest</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="2.1" NAME="FindLocationFromKB" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="FindPerson" VALUE=""/>
  </SUBTASK>
  <SUBTASK ID="3" NAME="Move_to_location">
    <TARGET>guest</TARGET>
    <SHOBJECT>guest</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="3.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="3.2" NAME="Navigation" VALUE=""/>
    <RECOVERY STEP="3.2" TRIGGER="FAILURE" RETRYFROM="3.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="4" NAME="Guide_person">
    <TARGET>living_room</TARGET>
    <SHOBJECT>guest</SHOBJECT>
    <NUMAT>4</NUMAT>
    <ATOMICACTION ID="4.1" NAME="GreetPerson" VALUE="guest"/>
    <ATOMICACTION ID="4.2" NAME="PromptToUserVoice" VALUE="Please follow me to the {target}"/>
    <ATOMICACTION ID="4.3" NAME="GuidePerson" VALUE=""/>
    <ATOMICACTION ID="4.4" NAME="PromptToUserVoice" VALUE="Here is the {target}"/>
    <RECOVERY STEP="4.3" TRIGGER="FAILURE" REASON="path_blocked" RETRYFROM="4.3" MAXATTEMPTS="2"/>
  </SUBTASK>
  <RECOVERY STEP="4" TRIGGER="FAILURE" REASON="person_absent" RETRYFROM="2" MAXATTEMPTS="2"/>
</CASE>
