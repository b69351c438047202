. "$(dirname "${BASH_SOURCE[0]}")/../lib.sh"
cd "$W"; M=in/model.osim; K=in/kin.mot; T=in/markers.trc; G=in/grf.mot; X=in/loads.xml; S=in/sprinter.osim
# st NAME [sed] [append]: in/x_NAME.toml, torque-driven demo study, output out/NAME/run
st() {
cat >in/x_$1.toml <<T
[model]
file = "model.osim"
muscles = false

[contact]
calibrate = []

[solver]
max_iterations = 0

[output]
folder = "$W/out/$1/run"

[[trial]]
name = "demo"
kinematics = "kin.mot"
loads = "loads.xml"
intervals = 2
T
[ -n "${2:-}" ] && sed -i "$2" in/x_$1.toml
[ -n "${3:-}" ] && printf '%b\n' "$3" >>in/x_$1.toml
return 0
}
tk() { local mode=$1 n=$2; shift 2; run $mode toml $n track in/x_$n.toml --no-report "$@"; }
