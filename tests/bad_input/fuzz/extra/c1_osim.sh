. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
python3 - <<'P'
import re
s=open('in/model.osim').read(); t=open('in/sprinter.osim').read()
def out(n,x): open('in/'+n+'.osim','w').write(x)
def joint(src,name):
    i=src.index('name="%s"'%name); i=src.rindex('<',0,i); tag=src[i+1:src.index(' ',i)]
    j=src.index('</%s>'%tag,i)+len('</%s>'%tag); return i,j,tag
i,j,tag=joint(s,'ankle_r'); a=s[i:j]
# weld joint replacing ankle (no coordinates)
w=re.sub(r'<coordinates>.*?</coordinates>','',a).replace('<PinJoint','<WeldJoint').replace('</PinJoint>','</WeldJoint>')
out('e_weld_ankle', s[:i]+w+s[j:])
out('e_slider_ankle', s[:i]+a.replace('PinJoint','SliderJoint')+s[j:])
out('e_ball_ankle', s[:i]+a.replace('PinJoint','BallJoint')+s[j:])
out('e_free_ankle', s[:i]+a.replace('PinJoint','FreeJoint')+s[j:])
out('e_universal_ankle', s[:i]+a.replace('PinJoint','UniversalJoint')+s[j:])
out('e_planar_ankle', s[:i]+a.replace('PinJoint','PlanarJoint')+s[j:])
out('e_gimbal_ankle', s[:i]+a.replace('PinJoint','GimbalJoint')+s[j:])
out('e_no_socket_parent', s[:i]+a.replace('<socket_parent_frame>tibia_r_offset</socket_parent_frame>','')+s[j:])
out('e_no_socket_child', s[:i]+a.replace('<socket_child_frame>calcn_r_offset</socket_child_frame>','')+s[j:])
out('e_socket_frame_absent', s[:i]+a.replace('<socket_parent_frame>tibia_r_offset<','<socket_parent_frame>no_such_offset<')+s[j:])
out('e_socket_abs_path', s[:i]+a.replace('<socket_parent_frame>tibia_r_offset<','<socket_parent_frame>/bodyset/tibia_r<')+s[j:])
out('e_frame_parent_empty', s[:i]+a.replace('<socket_parent>/bodyset/tibia_r</socket_parent>','<socket_parent></socket_parent>')+s[j:])
out('e_frames_removed', s[:i]+re.sub(r'<frames>.*?</frames>','',a)+s[j:])
out('e_child_is_parent', s[:i]+a.replace('<socket_parent>/bodyset/calcn_r</socket_parent>','<socket_parent>/bodyset/tibia_r</socket_parent>')+s[j:])
out('e_child_ground', s[:i]+a.replace('<socket_parent>/bodyset/calcn_r</socket_parent>','<socket_parent>/ground</socket_parent>')+s[j:])
# calcn_r has two parent joints
out('e_two_parents', s[:i]+a+a.replace('name="ankle_r"','name="ankle_r2"').replace('"ankle_angle_r"','"ankle_angle_r2"')+s[j:])
# orphan body (no joint)
out('e_orphan_body', s.replace('</objects></BodySet>','<Body name="orphan"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body></objects></BodySet>',1))
# coordinate zero range
out('e_range_zero', s.replace('<range>-0.7 0.7</range>','<range>0 0</range>',1))
out('e_range_huge', s.replace('<range>-0.7 0.7</range>','<range>-1e8 1e8</range>',1))
out('e_axis_nonunit', s.replace('<axis>0 0 1</axis>','<axis>0 0 5</axis>',1))
out('e_axis_parallel', s.replace('<TransformAxis name="rotation2"><coordinates>pelvis_list</coordinates><axis>1 0 0</axis>','<TransformAxis name="rotation2"><coordinates>pelvis_list</coordinates><axis>0 0 1</axis>',1))
# transform axis references another joint's coordinate
i2,j2,_=joint(s,'knee_r'); k=s[i2:j2]
out('e_axis_foreign_coord', s[:i2]+k.replace('<coordinates>knee_angle_r</coordinates><axis>0 0 1</axis>','<coordinates>hip_flexion_r</coordinates><axis>0 0 1</axis>',1)+s[j2:])
out('e_axis_two_coords', s[:i2]+k.replace('<coordinates>knee_angle_r</coordinates><axis>0 0 1</axis>','<coordinates>knee_angle_r knee_angle_r</coordinates><axis>0 0 1</axis>',1)+s[j2:])
out('e_spatial_missing', s[:i2]+re.sub(r'<SpatialTransform>.*</SpatialTransform>','',k)+s[j2:])
out('e_spatial_4axes', s[:i2]+re.sub(r'<TransformAxis name="translation3">.*?</TransformAxis>','',k)+s[j2:])
# xml tricks
out('e_cdata_mass', s.replace('<mass>11.0</mass>','<mass><![CDATA[11.0]]></mass>',1))
out('e_comment_mass', s.replace('<mass>11.0</mass>','<mass><!-- kg -->11.0</mass>',1))
out('e_xxe', s.replace('<OpenSimDocument','<!DOCTYPE m [<!ENTITY xx SYSTEM "file:///etc/passwd">]>\n<OpenSimDocument',1).replace('<Body name="torso">','<Body name="&xx;">',1))
out('e_newline_ref', s.replace('<socket_parent>/bodyset/tibia_r</socket_parent><translation>0 -0.43 0</translation>','<socket_parent>/bodyset/no&#10;body</socket_parent><translation>0 -0.43 0</translation>',1))
out('e_newline_name', s.replace('<Body name="torso">','<Body name="tor&#10;so">',1))
out('e_long_ref', s.replace('<socket_parent>/bodyset/tibia_r</socket_parent><translation>0 -0.43 0</translation>','<socket_parent>/bodyset/'+'x'*20000+'</socket_parent><translation>0 -0.43 0</translation>',1))
out('e_long_coord_ref', s[:i2]+k.replace('<coordinates>knee_angle_r</coordinates><axis>0 0 1</axis>','<coordinates>'+'c'*20000+'</coordinates><axis>0 0 1</axis>',1)+s[j2:])
out('e_long_joint_type', s[:i]+a.replace('PinJoint','Q'*20000)+s[j:])
out('e_version_3', s.replace('Version="40000"','Version="30000"',1))
out('e_orientation_nan', s.replace('<translation>0 -0.43 0</translation><orientation>0 0 0</orientation>','<translation>0 -0.43 0</translation><orientation>0 nan 0</orientation>',1))
out('e_orientation_huge', s.replace('<translation>0 -0.43 0</translation><orientation>0 0 0</orientation>','<translation>0 -0.43 0</translation><orientation>0 1e8 0</orientation>',1))
out('e_marker_on_offset', s.replace('<Marker name="RHEE"><socket_parent_frame>/bodyset/calcn_r','<Marker name="RHEE"><socket_parent_frame>/jointset/ankle_r/calcn_r_offset',1))
out('e_marker_on_joint', s.replace('<Marker name="RHEE"><socket_parent_frame>/bodyset/calcn_r','<Marker name="RHEE"><socket_parent_frame>/jointset/ankle_r',1))
out('e_no_ground', s.replace('<Ground name="ground" />','',1))
out('e_two_grounds', s.replace('<Ground name="ground" />','<Ground name="ground" /><Ground name="ground" />',1))
out('e_body_named_ground', s.replace('<Body name="torso">','<Body name="ground">',1).replace('/bodyset/torso','/bodyset/ground'))
out('e_mass_attr', s.replace('<Body name="pelvis"><mass>11.0</mass>','<Body name="pelvis" mass="11.0">',1))
out('e_locked_all', s.replace('<locked>false</locked>','<locked>true</locked>'))
out('e_inertia_offdiag_huge', s.replace('<inertia>0.1 0.09 0.06 0 0 0</inertia>','<inertia>0.1 0.09 0.06 5 5 5</inertia>',1))
# huge model: 3000-body chain
bodies=''.join('<Body name="b%d"><mass>0.01</mass><mass_center>0 0 0</mass_center><inertia>0.001 0.001 0.001 0 0 0</inertia></Body>'%n for n in range(3000))
joints=''.join('<PinJoint name="j%d"><socket_parent_frame>p%d</socket_parent_frame><socket_child_frame>c%d</socket_child_frame><coordinates><Coordinate name="q%d"><default_value>0</default_value><range>-1 1</range><clamped>true</clamped><locked>false</locked></Coordinate></coordinates><frames><PhysicalOffsetFrame name="p%d"><socket_parent>%s</socket_parent><translation>0 -0.001 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame><PhysicalOffsetFrame name="c%d"><socket_parent>/bodyset/b%d</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames></PinJoint>'%(n,n,n,n,n,'/bodyset/torso' if n==0 else '/bodyset/b%d'%(n-1),n,n) for n in range(3000))
out('e_huge_chain', s.replace('</objects></BodySet>',bodies+'</objects></BodySet>',1).replace('</objects></JointSet>',joints+'</objects></JointSet>',1))
# sprinter: moving path point referencing absent coordinate; muscle with all points same location
out('e_mpp_absent_coord', t.replace('<socket_x_coordinate>/jointset/knee_r/knee_angle_r</socket_x_coordinate>','<socket_x_coordinate>/jointset/knee_r/nosuch</socket_x_coordinate>',1))
out('e_mpp_no_socket', t.replace('<socket_x_coordinate>/jointset/knee_r/knee_angle_r</socket_x_coordinate>','',1))
out('e_mpp_spline_nan', t.replace('<y>0.0369508 0.0443028','<y>nan 0.0443028',1))
out('e_muscle_pts_same', re.sub(r'(<DeGrooteFregly2016Muscle name="gem_r">.*?</DeGrooteFregly2016Muscle>)', lambda m: re.sub(r'<location>[^<]*</location>','<location>0 0 0</location>',m.group(1)), t, count=1, flags=re.S))
out('e_muscle_far', re.sub(r'(<DeGrooteFregly2016Muscle name="gem_r">.*?</DeGrooteFregly2016Muscle>)', lambda m: re.sub(r'<location>[^<]*</location>','<location>1e8 0 0</location>',m.group(1),count=1), t, count=1, flags=re.S))
out('e_muscle_nopath', re.sub(r'(<DeGrooteFregly2016Muscle name="gem_r">)<GeometryPath.*?</GeometryPath>', r'\1', t, count=1, flags=re.S))
out('e_muscle_lopt_tiny', t.replace('<optimal_fiber_length>','<optimal_fiber_length>1e-12',1).replace('<optimal_fiber_length>1e-12','<optimal_fiber_length>1e-12</optimal_fiber_length><x>',1) if False else re.sub(r'<optimal_fiber_length>[^<]*<','<optimal_fiber_length>1e-9<',t,count=1))
out('e_muscle_tsl_huge', re.sub(r'<tendon_slack_length>[^<]*<','<tendon_slack_length>1e8<',t,count=1))
out('e_muscle_strain_zero', re.sub(r'<tendon_strain_at_one_norm_force>[^<]*<','<tendon_strain_at_one_norm_force>0<',t,count=1))
out('e_muscle_vmax_neg', re.sub(r'<max_contraction_velocity>[^<]*<','<max_contraction_velocity>-10<',t,count=1))
P
for f in e_weld_ankle e_slider_ankle e_ball_ankle e_free_ankle e_universal_ankle e_planar_ankle e_gimbal_ankle e_no_socket_parent e_no_socket_child e_socket_frame_absent e_socket_abs_path e_frame_parent_empty e_frames_removed e_child_is_parent e_child_ground e_two_parents e_orphan_body e_range_zero e_range_huge e_axis_nonunit e_axis_parallel e_axis_foreign_coord e_axis_two_coords e_spatial_missing e_spatial_4axes e_cdata_mass e_comment_mass e_xxe e_newline_ref e_newline_name e_long_ref e_long_coord_ref e_long_joint_type e_version_3 e_orientation_nan e_orientation_huge e_marker_on_offset e_marker_on_joint e_no_ground e_two_grounds e_body_named_ground e_mass_attr e_locked_all e_inertia_offdiag_huge e_huge_chain e_mpp_absent_coord e_mpp_no_socket e_mpp_spline_nan e_muscle_pts_same e_muscle_far e_muscle_nopath e_muscle_lopt_tiny e_muscle_tsl_huge e_muscle_strain_zero e_muscle_vmax_neg; do
  run any osim mi_$f model-info in/$f.osim
done
