<?xml version="1.0" encoding="UTF-8"?>
<!-- Fetch a book: the multi-level sub-case that bring-book refers to (CASEREF). If the box grasp slips, the alternative tries a pinch grasp. -->
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="fetch-book">
  <CTASKCATEGORY>fetch</CTASKCATEGORY>
  <CHANDLINGOBJECT>book</CHANDLINGOBJECT>
  <OBJECTSTATE></OBJECTSTATE>
  <CONTAINER></CONTAINER>
  <CONTEXTINFORMATION>
    <LOCATION>living_room</LOCATION>
    <USER></USER>
    <TIME></TIME>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="hand-made" USAGE="0" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>Find the book on the shelf, go to it and take it (a sub-case of bring-book)</DESCRIPTION>
  </METADATA>
  <NUMST>3</NUMST>
  <SUBTASK ID="1" NAME="Find_object">
    <TARGET>living_room</TARGET>
    <SHOBJECT>book</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="1.1" NAME="FindLocationFromKB" VALUE=""/>
    <ATOMICACTION ID="1.2" NAME="FindLocationFromVision" VALUE="far"/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Move_to_location">
    <TARGET>book</TARGET>
    <SHOBJECT>book</SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="2.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="Navigation" VALUE=""/>
    <ATOMICACTION ID="2.3" NAME="FindLocationFromVision" VALUE="near"/>
    <RECOVERY STEP="2.3" TRIGGER="FAILURE" RETRYFROM="2.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <SUBTASK ID="3" NAME="Grasp_object">
    <TARGET>book</TARGET>
    <SHOBJECT>book</SHOBJECT>
    <NUMAT>5</NUMAT>
    <ATOMICACTION ID="3.1" NAME="CalculateGraspType" VALUE=""/>
    <ATOMICACTION ID="3.2" NAME="InvokeArmMotionPlanner" VALUE=""/>
    <ATOMICACTION ID="3.3" NAME="PreshapeGripper" VALUE=""/>
    <ATOMICACTION ID="3.4" NAME="GraspBox" VALUE=""/>
    <ATOMICACTION ID="3.5" NAME="VerifyGrasp" VALUE=""/>
    <RECOVERY STEP="3.3" TRIGGER="FAILURE" RETRYFROM="3.2" MAXATTEMPTS="3"/>
    <RECOVERY STEP="3.4" TRIGGER="FAILURE" REASON="slipped">
      <ALTERNATIVE ID="3a" NAME="Grasp_object">
        <TARGET>book</TARGET>
        <SHOBJECT>book</SHOBJECT>
        <NUMAT>4</NUMAT>
        <ATOMICACTION ID="3a.1" NAME="MoveArm" VALUE="ready"/>
        <ATOMICACTION ID="3a.2" NAME="InvokeArmMotionPlanner" VALUE=""/>
        <ATOMICACTION ID="3a.3" NAME="PreshapeGripper" VALUE="pinch"/>
        <ATOMICACTION ID="3a.4" NAME="Grasp" VALUE=""/>
      </ALTERNATIVE>
    </RECOVERY>
  </SUBTASK>
</CASE>
