<?xml version="1.0" encoding="UTF-8"?>
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="recovery-duplicate">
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
    <RECOVERY STEP="2.3" TRIGGER="FAILURE" RETRYFROM="2.1" MAXATTEMPTS="3"/>
    <RECOVERY STEP="2.3" TRIGGER="FAILURE">
      <ALTERNATIVE ID="2a" NAME="Ask_user">
        <NUMAT>1</NUMAT>
        <ATOMICACTION ID="2a.1" NAME="AskUser" VALUE="Where is the coke?"/>
      </ALTERNATIVE>
    </RECOVERY>
  </SUBTASK>
</CASE>
