. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
st base; time tk any base
