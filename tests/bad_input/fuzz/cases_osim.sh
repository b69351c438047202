#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"; M=in/model.osim
v() { sed -e "$3" "$2" >"in/$1"; }   # v NAME SRC SED
mi() { run "${2:-bad}" osim "osim_$1" model-info "in/$1.osim"; }
v o_no_bodyset.osim $M 's|<BodySet name="bodyset"><objects>||; s|</objects></BodySet>||'; mi o_no_bodyset
v o_dup_body.osim $M 's|<Body name="femur_l">|<Body name="femur_r">|'; mi o_dup_body
v o_dup_coord.osim $M 's|<Coordinate name="hip_adduction_r">|<Coordinate name="hip_flexion_r">|'; mi o_dup_coord
v o_dup_joint.osim $M 's|<CustomJoint name="hip_l">|<CustomJoint name="hip_r">|'; mi o_dup_joint
v o_dup_marker.osim $M 's|<Marker name="LASI">|<Marker name="RASI">|'; mi o_dup_marker
v o_unknown_joint.osim $M 's|<PinJoint name="ankle_r">|<WarpJoint name="ankle_r">|; s|</PinJoint>\(<CustomJoint name="hip_l">\)|</WarpJoint>\1|'; mi o_unknown_joint
v o_empty_body_name.osim $M 's|<Body name="torso">|<Body name="">|'; mi o_empty_body_name
v o_empty_coord_name.osim $M 's|<Coordinate name="lumbar_bending">|<Coordinate name="">|'; mi o_empty_coord_name
v o_mass_empty.osim $M '0,/<mass>[^<]*</s//<mass></'; mi o_mass_empty
v o_mass_hex.osim $M '0,/<mass>[^<]*</s//<mass>0x1p4</'; mi o_mass_hex any
v o_mass_trailing.osim $M '0,/<mass>[^<]*</s//<mass>11kg</'; mi o_mass_trailing
v o_mass_two.osim $M '0,/<mass>[^<]*</s//<mass>11 12</'; mi o_mass_two
v o_mass_huge_exp.osim $M '0,/<mass>[^<]*</s//<mass>1e400</'; mi o_mass_huge_exp
v o_mass_zero_all.osim $M 's|<mass>[^<]*</mass>|<mass>0</mass>|g'; mi o_mass_zero_all
v o_mass_denorm.osim $M 's|<mass>[^<]*</mass>|<mass>1e-320</mass>|g'; mi o_mass_denorm
v o_masscenter_nan.osim $M '0,/<mass_center>[^<]*</s//<mass_center>0 nan 0</'; mi o_masscenter_nan
v o_masscenter_short.osim $M '0,/<mass_center>[^<]*</s//<mass_center>0 1</'; mi o_masscenter_short
v o_inertia_huge.osim $M '0,/<inertia>[^<]*</s//<inertia>1e308 1e308 1e308 0 0 0</'; mi o_inertia_huge
v o_gravity_nan.osim $M 's|<gravity>[^<]*<|<gravity>0 nan 0<|'; mi o_gravity_nan
v o_gravity_short.osim $M 's|<gravity>[^<]*<|<gravity>0 -9.8<|'; mi o_gravity_short
v o_range_reversed.osim $M '0,/<range>[^<]*</s//<range>1 -1</'; mi o_range_reversed
v o_range_one.osim $M '0,/<range>[^<]*</s//<range>1</'; mi o_range_one
v o_range_empty.osim $M '0,/<range>[^<]*</s//<range></'; mi o_range_empty
v o_default_outside.osim $M '0,/<default_value>[^<]*</s//<default_value>1e300</'; mi o_default_outside any
v o_locked_word.osim $M '0,/<locked>[^<]*</s//<locked>perhaps</'; mi o_locked_word
v o_clamped_word.osim $M '0,/<clamped>[^<]*</s//<clamped>2</'; mi o_clamped_word
v o_axis_zero.osim $M '0,/<axis>[^<]*</s//<axis>0 0 0</'; mi o_axis_zero
v o_axis_nan.osim $M '0,/<axis>[^<]*</s//<axis>0 nan 1</'; mi o_axis_nan
v o_translation_inf.osim $M '0,/<translation>[^<]*</s//<translation>0 inf 0</'; mi o_translation_inf
v o_spline_one_point.osim $M '0,/<x>[^<]*<\/x><y>[^<]*</s//<x>0.1<\/x><y>0.2</'; mi o_spline_one_point
v o_spline_zero_points.osim $M '0,/<x>[^<]*<\/x><y>[^<]*</s//<x><\/x><y></'; mi o_spline_zero_points
v o_spline_mismatch.osim $M '0,/<x>[^<]*<\/x><y>[^<]*</s//<x>-1 0 1<\/x><y>0 1</'; mi o_spline_mismatch
v o_spline_dup_x.osim $M '0,/<x>[^<]*<\/x>/s//<x>-2.1 -1.6 -1.1 -1.1 -0.2 0.0 0.2<\/x>/'; mi o_spline_dup_x
v o_spline_desc_x.osim $M '0,/<x>[^<]*<\/x>/s//<x>0.2 0.0 -0.2 -0.6 -1.1 -1.6 -2.1<\/x>/'; mi o_spline_desc_x
v o_spline_two_points.osim $M '0,/<x>[^<]*<\/x><y>[^<]*</s//<x>-1 1<\/x><y>0 0.01</'; mi o_spline_two_points any
v o_spline_nan_y.osim $M '0,/<y>[^<]*</s//<y>-0.0030 nan 0.0042 0.0030 -0.0010 -0.0035 -0.0052</'; mi o_spline_nan_y
v o_natcubic_one.osim $M '0,/<SimmSpline name="function"><x>[^<]*<\/x><y>[^<]*<\/y><\/SimmSpline>/s//<NaturalCubicSpline name="function"><x>0<\/x><y>0<\/y><\/NaturalCubicSpline>/'; mi o_natcubic_one
v o_natcubic_three.osim $M '0,/<SimmSpline name="function"><x>[^<]*<\/x><y>[^<]*<\/y><\/SimmSpline>/s//<NaturalCubicSpline name="function"><x>-1 0 1<\/x><y>0 0.001 0<\/y><\/NaturalCubicSpline>/'; mi o_natcubic_three any
v o_constant_empty.osim $M '0,/<Constant name="function"><value>[^<]*</s//<Constant name="function"><value></'; mi o_constant_empty
v o_constant_nan.osim $M '0,/<Constant name="function"><value>[^<]*</s//<Constant name="function"><value>nan</'; mi o_constant_nan
v o_constant_novalue.osim $M '0,/<Constant name="function"><value>[^<]*<\/value>/s//<Constant name="function">/'; mi o_constant_novalue any
v o_linear_one_coef.osim $M '0,/<coefficients>[^<]*</s//<coefficients>1</'; mi o_linear_one_coef
v o_unknown_function.osim $M '0,/<Constant name="function"><value>0<\/value><\/Constant>/s//<MysteryFunction name="function"><value>0<\/value><\/MysteryFunction>/'; mi o_unknown_function
v o_coord_missing_ref.osim $M '0,/<coordinates>hip_flexion_r<\/coordinates>/s//<coordinates>no_such_coord<\/coordinates>/'; mi o_coord_missing_ref
v o_socket_missing_body.osim $M '0,/<socket_parent>\/bodyset\/femur_r</s//<socket_parent>\/bodyset\/nobody</'; mi o_socket_missing_body
v o_marker_missing_body.osim $M 's|<Marker name="RASI"><socket_parent_frame>/bodyset/pelvis|<Marker name="RASI"><socket_parent_frame>/bodyset/ghost|'; mi o_marker_missing_body
v o_marker_nan.osim $M 's|<location>0.02 0.02 0.12</location>|<location>nan 0.02 0.12</location>|'; mi o_marker_nan
v o_loop_joint.osim $M 's|<socket_parent>/ground</socket_parent>|<socket_parent>/bodyset/torso</socket_parent>|'; mi o_loop_joint
v o_bad_version.osim $M 's|Version="40000"|Version="banana"|'; mi o_bad_version any
v o_no_root.osim $M 's|<OpenSimDocument Version="40000">||; s|</OpenSimDocument>||'; mi o_no_root any
v o_two_models.osim $M 's|</Model></OpenSimDocument>|</Model><Model name="b"/></OpenSimDocument>|'; mi o_two_models any
v o_unclosed_attr.osim $M 's|<Body name="torso">|<Body name="torso>|'; mi o_unclosed_attr
v o_entity.osim $M '1a <!DOCTYPE x [<!ENTITY a "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;"><!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;"><!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;"><!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;"><!ENTITY g "&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;">]>' ; sed -i 's|<Model name="sprintsim_demo">|<Model name="\&g;">|' in/o_entity.osim; mi o_entity any
v o_utf16.osim $M ''; iconv -f UTF-8 -t UTF-16 in/o_utf16.osim > in/o_utf16b.osim; mi o_utf16b
v o_unicode_name.osim $M 's|<Body name="torso">|<Body name="tørsø_体">|; s|/bodyset/torso|/bodyset/tørsø_体|g'; mi o_unicode_name any
v o_nul.osim $M ''; printf '\0\0\0' >> in/o_nul.osim; mi o_nul any
python3 -c "
import sys; s=open('in/model.osim').read(); s=s.replace('<mass>11.0</mass>','<mass>'+'1'*200000+'</mass>',1); open('in/o_longnum.osim','w').write(s)"; mi o_longnum
python3 -c "
s=open('in/model.osim').read(); s=s.replace('<Body name=\"pelvis\">','<Body name=\"'+'p'*5000+'\">',1); open('in/o_longname.osim','w').write(s)"; mi o_longname
python3 -c "
s=open('in/model.osim').read(); open('in/o_deep.osim','w').write(s.replace('<Ground name=\"ground\" />','<Ground name=\"ground\" />'+'<a>'*100000+'</a>'*100000,1))"; mi o_deep any
v o_no_coordinates.osim $M 's|<Coordinate name="[^"]*">.*</Coordinate></coordinates>|</coordinates>|'; mi o_no_coordinates
# muscle model (sprinter)
S=in/sprinter.osim
v o_mus_fmax_neg.osim $S '0,/<max_isometric_force>[^<]*</s//<max_isometric_force>-1</'; mi o_mus_fmax_neg
v o_mus_lopt_zero.osim $S '0,/<optimal_fiber_length>[^<]*</s//<optimal_fiber_length>0</'; mi o_mus_lopt_zero
v o_mus_penn_90.osim $S '0,/<pennation_angle_at_optimal>[^<]*</s//<pennation_angle_at_optimal>1.5707963267948966</'; mi o_mus_penn_90
v o_mus_one_point.osim $S '0,/<PathPoint name="glut_med1_r-P2">.*<\/PathPoint><\/objects>/s//<\/objects>/'; mi o_mus_one_point any
v o_mus_dup.osim $S 's|<DeGrooteFregly2016Muscle name="gem_r">|<DeGrooteFregly2016Muscle name="glut_med1_r">|'; mi o_mus_dup
v o_mus_nan_loc.osim $S '0,/<location>-0.0298333 0.0298333 0.119333</s//<location>-0.0298333 nan 0.119333</'; mi o_mus_nan_loc
v o_mus_empty_name.osim $S 's|<DeGrooteFregly2016Muscle name="gem_r">|<DeGrooteFregly2016Muscle name="">|'; mi o_mus_empty_name
v o_mus_tsl_neg.osim $S '0,/<tendon_slack_length>[^<]*</s//<tendon_slack_length>-0.1</'; mi o_mus_tsl_neg
v o_mus_bad_frame.osim $S '0,/<socket_parent_frame>\/bodyset\/pelvis<\/socket_parent_frame><location>-0.0298333/s//<socket_parent_frame>\/bodyset\/nowhere<\/socket_parent_frame><location>-0.0298333/'; mi o_mus_bad_frame
v o_mus_unknown_type.osim $S 's|<DeGrooteFregly2016Muscle name="gem_r">\(.*\)</DeGrooteFregly2016Muscle>|<FooMuscle name="gem_r">\1</FooMuscle>|'; mi o_mus_unknown_type any
run bad osim osim_fit_mus_fmax_neg fit-polynomials --model in/o_mus_fmax_neg.osim --output out/osim_fit_mus_fmax_neg/p.txt --samples 20
run bad osim osim_ik_dup_marker ik --model in/o_dup_marker.osim --markers in/markers.trc --output out/osim_ik_dup_marker/x.mot
run bad osim osim_ik_spline_one ik --model in/o_spline_one_point.osim --markers in/markers.trc --output out/osim_ik_spline_one/x.mot
