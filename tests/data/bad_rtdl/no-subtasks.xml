<?xml version="1.0" encoding="UTF-8"?>
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="no-subtasks">
  <CTASKCATEGORY>bring</CTASKCATEGORY>
  <NUMST>0</NUMST>
</CASE>
