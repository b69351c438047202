<?xml version="1.0" encoding="UTF-8"?>
<ContactLayout>
  <radius>0.02</radius>
  <static_friction>0.95</static_friction>
  <dynamic_friction>0.3</dynamic_friction>
  <viscous_friction>0.3</viscous_friction>
  <transition_velocity>0.1</transition_velocity>
  <stiffness><value>2500000</value><lower>100000</lower><upper>10000000</upper></stiffness>
  <dissipation><value>0.62</value><lower>0.01</lower><upper>2</upper></dissipation>
  <Sphere name="s1" body="toes_r">
    <location>0.0367229351169 -0.01 -0.0232292605682</location>
    <lower>0 -0.05 -0.04</lower>
    <upper>0.08 0 -0.001</upper>
  </Sphere>
  <Sphere name="s2" body="toes_r">
    <location>0.0370386049628 -0.01 0.0315022332865</location>
    <lower>0 -0.05 0.001</lower>
    <upper>0.08 0 0.06</upper>
  </Sphere>
  <Sphere name="s3" body="calcn_r">
    <location>0.0323517984363 -0.01 -0.00724354228983</location>
    <lower>-0.01 -0.05 -0.04</lower>
    <upper>0.07 0 0.01</upper>
  </Sphere>
  <Sphere name="s4" body="calcn_r">
    <location>0.0264157350486 -0.01 0.030573433777</location>
    <lower>-0.01 -0.05 0.011</lower>
    <upper>0.07 0 0.06</upper>
  </Sphere>
  <Sphere name="s5" body="calcn_r">
    <location>0.128237531975 -0.01 -0.0166038713507</location>
    <lower>0.071 -0.05 -0.05</lower>
    <upper>0.2 0 0</upper>
  </Sphere>
  <Sphere name="s6" body="calcn_r">
    <location>0.128263499812 -0.01 0.038400186507</location>
    <lower>0.071 -0.05 0.001</lower>
    <upper>0.2 0 0.07</upper>
  </Sphere>
</ContactLayout>
