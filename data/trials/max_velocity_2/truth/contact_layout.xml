<?xml version="1.0" encoding="UTF-8"?>
<ContactLayout>
  <radius>0.02</radius>
  <static_friction>0.95</static_friction>
  <dynamic_friction>0.3</dynamic_friction>
  <viscous_friction>0.3</viscous_friction>
  <transition_velocity>0.1</transition_velocity>
  <friction_smoothing>0.05</friction_smoothing>
  <stiffness><value>2500000</value><lower>100000</lower><upper>10000000</upper></stiffness>
  <dissipation><value>0.62</value><lower>0.01</lower><upper>2</upper></dissipation>
  <Sphere name="s1" body="toes_r">
    <location>0.0385498138967 -0.01 -0.0234451685062</location>
    <lower>0 -0.05 -0.04</lower>
    <upper>0.08 0 -0.001</upper>
  </Sphere>
  <Sphere name="s2" body="toes_r">
    <location>0.0368912087193 -0.01 0.0268806078009</location>
    <lower>0 -0.05 0.001</lower>
    <upper>0.08 0 0.06</upper>
  </Sphere>
  <Sphere name="s3" body="calcn_r">
    <location>0.0322753729801 -0.01 -0.00108256898664</location>
    <lower>-0.01 -0.05 -0.04</lower>
    <upper>0.07 0 0.01</upper>
  </Sphere>
  <Sphere name="s4" body="calcn_r">
    <location>0.0293769548608 -0.01 0.0297484209833</location>
    <lower>-0.01 -0.05 0.011</lower>
    <upper>0.07 0 0.06</upper>
  </Sphere>
  <Sphere name="s5" body="calcn_r">
    <location>0.130189562477 -0.01 -0.0180447556883</location>
    <lower>0.071 -0.05 -0.05</lower>
    <upper>0.2 0 0</upper>
  </Sphere>
  <Sphere name="s6" body="calcn_r">
    <location>0.128515978929 -0.01 0.0391740959326</location>
    <lower>0.071 -0.05 0.001</lower>
    <upper>0.2 0 0.07</upper>
  </Sphere>
</ContactLayout>
