#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"; M=in/model.osim
python3 - <<'P'
s=open('in/model.osim').read()
i=s.index('<PinJoint name="ankle_r">'); j=s.index('</PinJoint>',i)
open('in/o_unknown_joint2.osim','w').write(s[:i]+s[i:j].replace('<PinJoint','<WarpJoint',1)+'</WarpJoint>'+s[j+len('</PinJoint>'):])
P
run bad osim osim_o_unknown_joint2 model-info in/o_unknown_joint2.osim
for f in o_mus_lopt_zero o_mus_penn_90 o_mus_dup o_mus_empty_name o_mus_tsl_neg o_mus_unknown_type; do
  run bad osim "osim_fit_$f" fit-polynomials --model in/$f.osim --output out/osim_fit_$f/p.txt --samples 20 --validation-samples 5 --max-order 1
done
# track with denormal masses / reversed range / dup joint / unknown function (torque-driven study)
for f in o_mass_denorm o_range_reversed o_dup_joint o_unknown_function o_mass_hex; do
cat > in/t_$f.toml <<T
[model]
file = "$f.osim"
muscles = false
[contact]
calibrate = []
[solver]
max_iterations = 0
[output]
folder = "$W/out/osim_track_$f/run"
[[trial]]
name = "demo"
kinematics = "kin.mot"
loads = "loads.xml"
intervals = 4
T
run bad osim "osim_track_$f" track in/t_$f.toml --no-report
done
run bad osim osim_id_mass_denorm id --model in/o_mass_denorm.osim --kinematics in/kin.mot --loads in/loads.xml --cutoff -1 --output out/osim_id_mass_denorm/id.sto
