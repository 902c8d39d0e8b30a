<?xml version="1.0"?>
<!--
  One of the Twin Star II's two motors, as a JSBSim electric engine (shaft power only; JSBSim's
  FGElectric scales maximum shaft power by the throttle).

  35 W maximum shaft power per motor: the kit's recommended power is 6 V brushed 400-size
  motors on an 8-cell NiCd or 3-cell LiPo pack with a 30 A controller (Model Aviation, "Park
  View: Multiplex TwinStar II", D. Adams, Aug. 2007). A 400-size brushed motor at 9.6-11 V
  draws about 6-8 A, and at the ~50 % efficiency typical of brushed can motors that is
  30-40 W at the shaft; 35 W is the middle of that range (our estimate, not a measurement).
-->
<electric_engine name="permax400">
  <power unit="WATTS"> 35.0 </power>
</electric_engine>
