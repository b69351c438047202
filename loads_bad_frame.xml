<OpenSimDocument><ExternalLoads><objects>
<ExternalForce name="R">
<applied_to_body>calcn_r</applied_to_body><force_expressed_in_body>tibia_r</force_expressed_in_body><force_identifier>f_v</force_identifier><point_identifier>f_p</point_identifier></ExternalForce></objects></ExternalLoads></OpenSimDocument>
