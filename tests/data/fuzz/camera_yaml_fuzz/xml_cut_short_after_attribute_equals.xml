<?xml version="1.0"?>
<opencv_storage>
<imacitris>
  <s _id=
