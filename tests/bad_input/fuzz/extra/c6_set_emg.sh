. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
st sbase
ss() { local n=$1; shift; run "${MODE:-bad}" set "$n" track in/x_sbase.toml --output out/$n/run --no-report "$@"; }
ss set_trial_oob --set trial.5.intervals=3
ss set_trial_neg --set trial.-1.intervals=3
ss set_trial_huge --set trial.99999999999999999999.intervals=3
ss set_model_scalar --set model=1
ss set_coords_scalar --set weights.coordinates=5
ss set_stage_absent --set solver.stage.0.max_iterations=1
ss set_inject_newline --set $'solver.max_iterations=0\nmodel.file="nope.osim"'
ss set_inject_newline2 --set $'solver.tolerance=1e-3\n[bogus]'
ss set_key_long --set "$(printf 'k%.0s' {1..3000})=1"
ss set_val_long_str --set "trial.0.foot=\"$(printf 'f%.0s' {1..3000})\""
ss set_key_nl --set $'sol\nver.max_iterations=1'
ss set_eq_only --set '='
ss set_empty --set ''
ss set_dotdot_key --set 'solver..max_iterations=1'
ss set_quoted_key --set '"solver".max_iterations=0'
MODE=any ss set_quoted_key2 --set 'solver."max_iterations"=0'
ss set_unicode_key --set 'sölver.max_iterations=0'
MODE=any ss set_output_folder_input --set 'output.folder="in"'  # valid: --output wins
ss set_trial_name_up --set 'trial.0.name="../../../tmp/x"'
ss set_inline_table_trial --set 'trial.0={name="a"}'
ss set_trial_whole --set 'trial=[]'
ss set_kin_fifo --set 'trial.0.kinematics="fifo"'
ss set_table_value --set 'solver.max_iterations={a=1}'
ss set_date --set 'model.height=1979-05-27'
MODE=any ss set_spaces --set ' solver.max_iterations = 0 '
# EMG variants
emg() { local n=$1; shift; printf "$@" >in/$n.csv; st $n "s|^intervals = 2|intervals = 2\nemg = [\"$n.csv\"]|"; tk "${MODE:-bad}" $n; }
T0=0; mkemg() { python3 - "$@" <<'P'
import sys
n=sys.argv[1]; mode=sys.argv[2]
rows=[(i*0.001, 0.1+0.01*(i%7)) for i in range(601)]
if mode=='semicolon': txt='time;TA\n'+''.join('%g;%g\n'%r for r in rows)
elif mode=='quoted': txt='"time","TA"\n'+''.join('%g,%g\n'%r for r in rows)
elif mode=='bom': txt='\ufefftime,TA\n'+''.join('%g,%g\n'%r for r in rows)
elif mode=='crlf': txt='time,TA\r\n'+''.join('%g,%g\r\n'%r for r in rows)
elif mode=='backwards': txt='time,TA\n'+''.join('%g,%g\n'%r for r in reversed(rows))
elif mode=='dupchan': txt='time,TA,TA\n'+''.join('%g,%g,%g\n'%(r[0],r[1],r[1]) for r in rows)
elif mode=='emptychan': txt='time,,TA\n'+''.join('%g,%g,%g\n'%(r[0],r[1],r[1]) for r in rows)
elif mode=='onlytime': txt='time\n'+''.join('%g\n'%r[0] for r in rows)
elif mode=='Time': txt='Time,TA\n'+''.join('%g,%g\n'%r for r in rows)
elif mode=='frame': txt='frame,TA\n'+''.join('%d,%g\n'%(i,r[1]) for i,r in enumerate(rows))
elif mode=='outside': txt='time,TA\n'+''.join('%g,%g\n'%(r[0]+100,r[1]) for r in rows)
elif mode=='negative': txt='time,TA\n'+''.join('%g,%g\n'%(r[0],-r[1]) for r in rows)
elif mode=='huge': txt='time,TA\n'+''.join('%g,%g\n'%(r[0],1e300) for r in rows)
elif mode=='zero': txt='time,TA\n'+''.join('%g,0\n'%(r[0]) for r in rows)
elif mode=='missingval': txt='time,TA,VL\n'+''.join('%g,%g\n'%r for r in rows)
elif mode=='trailingcomma': txt='time,TA,\n'+''.join('%g,%g,\n'%r for r in rows)
elif mode=='longline': txt='time,'+','.join('C%d'%i for i in range(200000))+'\n'+'0,1\n'
elif mode=='longname': txt='time,'+'N'*5000+'\n'+''.join('%g,%g\n'%r for r in rows)
elif mode=='nlname': txt='time,"T\nA"\n'+''.join('%g,%g\n'%r for r in rows)
elif mode=='tabs': txt='time\tTA\n'+''.join('%g\t%g\n'%r for r in rows)
elif mode=='tworows': txt='time,TA\n0.1,1\n0.2,1\n'
elif mode=='step_tiny': txt='time,TA\n'+''.join('%.9f,%g\n'%(0.1+i*1e-9,r[1]) for i,r in enumerate(rows))
elif mode=='unicode': txt='time,TÄ✓\n'+''.join('%g,%g\n'%r for r in rows)
open('in/'+n+'.csv','w').write(txt)
P
st $1 "s|^intervals = 2|intervals = 2\nemg = [\"$1.csv\"]|"; tk "${3:-bad}" $1; }
mkemg em_semicolon semicolon; mkemg em_quoted quoted any; mkemg em_bom bom any; mkemg em_crlf crlf any; mkemg em_backwards backwards
mkemg em_dupchan dupchan; mkemg em_emptychan emptychan; mkemg em_onlytime onlytime; mkemg em_Time Time any; mkemg em_frame frame
mkemg em_outside outside; mkemg em_negative negative any; mkemg em_huge huge; mkemg em_zero zero any; mkemg em_missingval missingval
mkemg em_trailingcomma trailingcomma any; mkemg em_longline longline; mkemg em_longname longname any; mkemg em_nlname nlname any; mkemg em_tabs tabs
mkemg em_tworows tworows any; mkemg em_step_tiny step_tiny; mkemg em_unicode unicode any
st em_twice 's|^intervals = 2|intervals = 2\nemg = ["emg.csv", "emg.csv"]|'; tk any em_twice
st em_map_unknown 's|^intervals = 2|intervals = 2\nemg = ["em_zero.csv"]\nemg_muscles = { TA = ["nosuch_mtu"] }|'; tk bad em_map_unknown
st em_map_chan_unknown 's|^intervals = 2|intervals = 2\nemg = ["em_zero.csv"]\nemg_muscles = { NOPE = ["tib_ant_r"] }|'; tk bad em_map_chan_unknown
st em_map_empty 's|^intervals = 2|intervals = 2\nemg = ["em_zero.csv"]\nemg_muscles = { TA = [] }|'; tk any em_map_empty
