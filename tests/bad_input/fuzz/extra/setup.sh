#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/../lib.sh"
chmod -R u+w "$W" 2>/dev/null; rm -rf "$W"; mkdir -p "$W/in" "$W/out"; : >"$RES"
cd "$W"
cp "$M0" in/model.osim; cp "$MS" in/sprinter.osim
timeout -k 5 60 "$TS" demo --output "$W/demo" --model "$M0" >demo.log 2>&1 || { echo demo failed; exit 1; }
cp demo/demo_markers.trc in/markers.trc; cp demo/demo_truth.mot in/kin.mot; cp demo/demo_grf.mot in/grf.mot
sed 's|<datafile>[^<]*</datafile>|<datafile>grf.mot</datafile>|' demo/demo_grf.xml >in/loads.xml
T=$REPO/data/trials/max_velocity_1
cp $T/polynomials.txt in/poly.txt; cp $T/sprint_emg.csv in/emg.csv; cp $T/sprint_kinematics.mot in/skin.mot
cp $T/sprint_grf.mot in/sgrf.mot; sed 's|<datafile>[^<]*</datafile>|<datafile>sgrf.mot</datafile>|' $T/sprint_grf.xml >in/sloads.xml
mkdir in/folder; mkfifo in/fifo
