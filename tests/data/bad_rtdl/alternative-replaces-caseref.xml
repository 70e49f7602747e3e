<?xml version="1.0" encoding="UTF-8"?>
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="alternative-replaces-caseref">
  <CTASKCATEGORY>bring</CTASKCATEGORY>
  <NUMST>2</NUMST>
  <SUBTASK ID="1" NAME="Find_object" CASEREF="numst-mismatch">
    <TARGET>kitchen</TARGET>
    <SHOBJECT>coke</SHOBJECT>
    <NUMAT>0</NUMAT>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Move_to_location">
    <TARGET>coke</TARGET>
    <SHOBJECT>coke</SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="2.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="Navigation" VALUE=""/>
    <ATOMICACTION ID="2.3" NAME="FindLocationFromVision" VALUE="near"/>
    <RECOVERY STEP="2.3" TRIGGER="FAILURE" RETRYFROM="2.1" MAXATTEMPTS="3"/>
  </SUBTASK>
  <RECOVERY STEP="1" TRIGGER="FAILURE">
    <ALTERNATIVE ID="1a" NAME="Ask_user">
      <NUMAT>1</NUMAT>
      <ATOMICACTION ID="1a.1" NAME="AskUser" VALUE="Where is the coke?"/>
    </ALTERNATIVE>
  </RECOVERY>
</CASE>
