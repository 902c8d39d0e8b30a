<?xml version="1.0"?>
<!--
  Fixed-pitch 5 x 5 in two-blade propeller, as supplied with the Twin Star II kit (one per motor;
  S. Lewis, "Twinstar" build notes, steves-workshop.co.uk: "the supplied 5x5 propellers").

  Thrust and power coefficients against advance ratio J = V / (n D) follow the shape and levels
  measured for small fixed-pitch propellers of pitch/diameter near 1 at low Reynolds number by
  Brandt & Selig, "Propeller Performance Data at Low Reynolds Numbers", AIAA 2011-1255
  (static C_T about 0.10, C_P about 0.06; zero thrust near J = 0.95 for P/D = 1). The table is
  our smooth fit to those trends, not one measured propeller.

  Inertia: a 5 in nylon propeller of about 6 g modelled as a slender rod about its hub,
  I = m D^2 / 12 = 0.006 * 0.127^2 / 12 = 8.1e-6 kg m^2.
-->
<propeller name="prop_5x5">
  <ixx unit="KG*M2"> 8.1e-6 </ixx>
  <diameter unit="IN"> 5.0 </diameter>
  <numblades> 2 </numblades>
  <gearratio> 1.0 </gearratio>
  <table name="C_THRUST" type="internal">
    <tableData>
      -0.2   0.110
       0.0   0.105
       0.2   0.095
       0.4   0.078
       0.6   0.055
       0.8   0.025
       0.95  0.000
       1.1  -0.030
       1.5  -0.100
    </tableData>
  </table>
  <table name="C_POWER" type="internal">
    <tableData>
      -0.2   0.060
       0.0   0.060
       0.2   0.060
       0.4   0.057
       0.6   0.050
       0.8   0.036
       1.0   0.018
       1.2  -0.005
       1.5  -0.040
    </tableData>
  </table>
</propeller>
