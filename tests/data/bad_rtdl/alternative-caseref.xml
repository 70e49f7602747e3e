<?xml version="1.0" encoding="UTF-8"?>
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="alternative-caseref">
  <CTASKCATEGORY>bring</CTASKCATEGORY>
  <NUMST>2</NUMST>
  <SUBTASK ID="1" NAME="Find_object">
    <TARGET>kitchen</TARGET>
    <SHOBJECT>coke</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="1.1" NAME="FindLocationFromKB" VALUE=""/>
    <ATOMICACTION ID="1.2" NAME="FindLocationFromVision" VALUE="far"/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Move_to_location">
    <TARGET>coke</TARGET>
    <SHOBJECT>coke</SHOBJECT>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="2.1" NAME="InvokePathPlanner" VALUE=""/>
    <ATOMICACTION ID="2.2" NAME="Navigation" VALUE=""/>
    <ATOMICACTION ID="2.3" NAME="FindLocationFromVision" VALUE="near"/>
    <RECOVERY STEP="2.3" TRIGGER="FAILURE" REASON="not_visible">
      <ALTERNATIVE ID="2a" NAME="Find_object" CASEREF="numst-mismatch">
        <NUMAT>0</NUMAT>
      </ALTERNATIVE>
    </RECOVERY>
  </SUBTASK>
</CASE>
