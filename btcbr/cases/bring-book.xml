<?xml version="1.0" encoding="UTF-8"?>
<!-- Bring a book: sub-task 2 is the whole fetch-book case (multi-level RTDL); if it fails it is retried once more. -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="bring-book">
  <CTASKCATEGORY>bring</CTASKCATEGORY>
  <CHANDLINGOBJECT>book</CHANDLINGOBJECT>
  <OBJECTSTATE></OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>living_room</LOCATION>
    <USER>user</USER>
    <TIME></TIME>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Fetch the book from the shelf and hand it to the user</DESCRIPTION>
  </METADATA>
  <NUMST>4</NUMST>
  <SUBTASK ID="1" NAME="Get_command">
    <TARGET>user</TARGET>
    <SHOBJECT></SHOBJECT>
    <NUMAT>1</NUMAT>
    <ATOMICACTION ID="1.1" NAME="GetVoiceCommandFromUser" VALUE=""/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Grasp_object" CASEREF="fetch-book">
    <TARGET>shelf</TARGET>
    <SHOBJECT>book</SHOBJECT>
    <NUMAT>0</NUMAT>
  </SUBTASK>
  <SUBTASK ID="3" NAME="Move_to_location">
    <TARGET>user</TARGET>
    <SHOBJECT>book</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="3.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="3.2" NAME="Navigation" VALUE=""/>
    <RECOVERY STEP="3.2" TRIGGER="FAILURE" RETRYFROM="3.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="4" NAME="Handover_object">
    <TARGET>user</TARGET>
    <SHOBJECT>book</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="4.1" NAME="ConsultUserProfile" VALUE="user"/>
    <ATOMICACTION ID="4.2" NAME="HandOver" VALUE=""/>
  </SUBTASK>
  <RECOVERY STEP="2" TRIGGER="FAILURE" RETRYFROM="2" MAXATTEMPTS="2"/>
</CASE>
