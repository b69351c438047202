#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"; M=in/model.osim; K=in/kin.mot; G=in/grf.mot; X=in/loads.xml
awk 'BEGIN{FS=OFS="\t"} NR>=7{NF=NF-1} {print}' $K >in/m_missing_last_col.mot
run any mot mot_m_missing_last_col id --model $M --kinematics in/m_missing_last_col.mot --cutoff 6 --output out/mot_m_missing_last_col/id.sto
awk 'BEGIN{FS=OFS="\t"} NR>=8 && NR%5==0{NF=NF-1} {print}' $K >in/m_ragged.mot
run bad mot mot_m_ragged id --model $M --kinematics in/m_ragged.mot --cutoff 6 --output out/mot_m_ragged/id.sto
awk 'BEGIN{FS=OFS="\t"} NR>=7{NF=NF-3} {print}' $G >in/g_no_torque2.mot
sed 's|<datafile>[^<]*<|<datafile>g_no_torque2.mot<|' $X >in/g_no_torque2.xml
run any mot grf_g_no_torque2 id --model $M --kinematics $K --loads in/g_no_torque2.xml --cutoff 6 --output out/grf_g_no_torque2/id.sto
awk 'BEGIN{FS=OFS="\t"} NR>=8{$12=1e300} {print}' $K >in/m_ankle_1e300.mot
run bad mot mot_ik_trialinfo_ankle_1e300 trial-info --loads $X --kinematics in/m_ankle_1e300.mot
awk 'BEGIN{FS=OFS="\t"} NR>=8{$5=1e300} {print}' $K >in/m_tx_1e300.mot
run bad mot mot_m_tx_1e300 id --model $M --kinematics in/m_tx_1e300.mot --cutoff 6 --output out/mot_m_tx_1e300/id.sto
awk 'BEGIN{FS=OFS="\t"} NR==40{$12=1e300} {print}' $K >in/m_ankle_spike.mot
run bad mot mot_m_ankle_spike_nofilter id --model $M --kinematics in/m_ankle_spike.mot --cutoff -1 --output out/mot_m_ankle_spike_nofilter/id.sto
awk 'BEGIN{FS=OFS="\t"} NR>=8{$12=1e300} {print}' $K | sed 's/^inDegrees=yes/inDegrees=no/' >in/m_ankle_1e300_rad.mot
run bad mot mot_m_ankle_1e300_rad id --model $M --kinematics in/m_ankle_1e300_rad.mot --cutoff -1 --output out/mot_m_ankle_1e300_rad/id.sto
