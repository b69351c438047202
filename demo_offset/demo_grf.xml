<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <ExternalLoads>
    <objects>
      <ExternalForce name="RightGRF">
        <applied_to_body>calcn_r</applied_to_body>
        <force_expressed_in_body>ground</force_expressed_in_body>
        <point_expressed_in_body>ground</point_expressed_in_body>
        <force_identifier>ground_force_r_v</force_identifier>
        <point_identifier>ground_force_r_p</point_identifier>
        <torque_identifier>ground_torque_r_</torque_identifier>
      </ExternalForce>
    </objects>
    <datafile>demo_grf.mot</datafile>
  </ExternalLoads>
</OpenSimDocument>
