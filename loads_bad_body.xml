<OpenSimDocument><ExternalLoads><objects>
<ExternalForce name="R">
<applied_to_body>calcn_rr</applied_to_body><force_identifier>ground_force_r_v</force_identifier><point_identifier>ground_force_r_p</point_identifier></ExternalForce></objects></ExternalLoads></OpenSimDocument>
