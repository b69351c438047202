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
    <location>0.0388071849103 -0.01 -0.0167091356167</location>
    <lower>0 -0.05 -0.04</lower>
    <upper>0.08 0 -0.001</upper>
  </Sphere>
  <Sphere name="s2" body="toes_r">
    <location>0.0397660170599 -0.01 0.0265954003206</location>
    <lower>0 -0.05 0.001</lower>
    <upper>0.08 0 0.06</upper>
  </Sphere>
  <Sphere name="s3" body="calcn_r">
    <location>0.0305587771896 -0.01 -0.00391815025349</location>
    <lower>-0.01 -0.05 -0.04</lower>
    <upper>0.07 0 0.01</upper>
  </Sphere>
  <Sphere name="s4" body="calcn_r">
    <location>0.0267156255492 -0.01 0.030449431193</location>
    <lower>-0.01 -0.05 0.011</lower>
    <upper>0.07 0 0.06</upper>
  </Sphere>
  <Sphere name="s5" body="calcn_r">
    <location>0.132317215756 -0.01 -0.0222269306081</location>
    <lower>0.071 -0.05 -0.05</lower>
    <upper>0.2 0 0</upper>
  </Sphere>
  <Sphere name="s6" body="calcn_r">
    <location>0.129349348235 -0.01 0.0379982233873</location>
    <lower>0.071 -0.05 0.001</lower>
    <upper>0.2 0 0.07</upper>
  </Sphere>
</ContactLayout>
