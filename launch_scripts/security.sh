# shellcheck shell=bash
# Sourced by launch_scripts/common.sh: DDS Security for the launch scripts, off unless SECURE=1
# (docs/security.md).
#   SECURE=1            every process gets its role's identity, the CA, governance and
#                       permissions (Cyclone's authentication, access-control and crypto plugins)
#   SECURITY_DIR=DIR    the credentials, as launch_scripts/make_security.sh makes them (default:
#                       a cached deployment in $ABEN_WORK/runs/security, made on first use)
#
#   aben_security_setup [--no-generate] ROLE...   checks (or makes) the credentials of ROLEs
#   CYCLONEDDS_URI="$(aben_security_uri ROLE)" prog ...   runs prog as ROLE
# Without SECURE=1 both change nothing.

# Debian's Cyclone DDS 0.10 (libddsc0debian) keeps its security plugins outside the linker's
# search path, so the config names them by file.
ABEN_SECURITY_PLUGINS="${ABEN_SECURITY_PLUGINS:-/usr/lib/x86_64-linux-gnu/libddsc0debian}"
ABEN_SECURITY_ROLES=(capture encoder decoder metrics inspect gateway)

aben_secure() { [ "${SECURE:-0}" = "1" ]; }

# The credentials folder (absolute path; it need not exist yet).
aben_security_dir() {
  local d="${SECURITY_DIR:-$ABEN_WORK/runs/security}"
  case "$d" in /*) ;; *) d="$PWD/$d";; esac
  echo "$d"
}

# Fails, naming the file, when ROLE's credentials are incomplete or out of date.
aben_security_check_role() {
  local dir="$1" role="$2" f
  for f in "$dir/ca.pem" "$dir/governance.p7s" "$dir/$role/cert.pem" "$dir/$role/key.pem" "$dir/$role/permissions.p7s"; do
    [ -r "$f" ] || { echo "aben: SECURE=1: $f is missing or unreadable (the $role role's credentials; launch_scripts/make_security.sh makes them)" >&2; return 1; }
  done
  if command -v openssl >/dev/null; then
    for f in "$dir/ca.pem" "$dir/$role/cert.pem"; do
      openssl x509 -in "$f" -noout -checkend 60 >/dev/null 2>&1 ||
        { echo "aben: SECURE=1: certificate $f has expired (or expires within a minute); make new credentials" >&2; return 1; }
    done
  fi
}

# aben_security_setup [--no-generate] ROLE...: with SECURE=1, makes sure the credentials of every
# ROLE are in aben_security_dir, making a whole deployment there when the folder holds none
# (unless --no-generate: hosts of one deployment must share its CA, so a host that joins
# others must be given theirs). Says on stdout which credentials the run uses.
aben_security_setup() {
  aben_secure || return 0
  local generate=1
  [ "${1:-}" = "--no-generate" ] && { generate=0; shift; }
  local dir role lib
  dir="$(aben_security_dir)"
  for lib in auth ac crypto; do
    [ -f "$ABEN_SECURITY_PLUGINS/libdds_security_$lib.so" ] || {
      echo "aben: SECURE=1: Cyclone's security plugin $ABEN_SECURITY_PLUGINS/libdds_security_$lib.so is missing (package libddsc0debian; or set ABEN_SECURITY_PLUGINS to their folder)" >&2
      return 1
    }
  done
  if [ ! -e "$dir/ca.pem" ]; then
    if [ "$generate" = 0 ]; then
      echo "aben: SECURE=1: no credentials in $dir; copy the deployment's (ca.pem, governance.p7s, roles.txt and one folder per role run here) from the host that made them, and set SECURITY_DIR" >&2
      return 1
    fi
    bash "$ABEN_ROOT/launch_scripts/make_security.sh" "$dir" >/dev/null || return 1
    echo "aben: SECURE=1: made new DDS Security credentials (deployment CA, governance, ${ABEN_SECURITY_ROLES[*]}) in $dir"
  else
    echo "aben: SECURE=1: DDS Security credentials from $dir"
  fi
  for role in "$@"; do aben_security_check_role "$dir" "$role" || return 1; done
  # Permissions made for an older role table (a component now reads or writes another topic)
  # would refuse that topic: re-signed here for the cached deployment, else an error.
  local want
  want="$(bash "$ABEN_ROOT/launch_scripts/make_security.sh" --print-roles)"
  if [ "$want" != "$(cat "$dir/roles.txt" 2>/dev/null)" ]; then
    if [ -z "${SECURITY_DIR:-}" ] && [ -r "$dir/ca.key" ]; then
      bash "$ABEN_ROOT/launch_scripts/make_security.sh" "$dir" --update-permissions >/dev/null || return 1
      echo "aben: SECURE=1: the permissions in $dir were made for other topics; re-signed them"
    else
      echo "aben: SECURE=1: the permissions in $dir were made for other topics than this aben's (compare $dir/roles.txt with: launch_scripts/make_security.sh --print-roles); re-sign them with: bash launch_scripts/make_security.sh $dir --update-permissions (on the host holding ca.key), then copy each role's permissions.p7s" >&2
      return 1
    fi
  fi
}

# aben_security_uri ROLE [DOMAIN]: the CYCLONEDDS_URI of a process of ROLE: the current one, plus
# (with SECURE=1) a <Security> section naming ROLE's identity and permissions. Cyclone reads a
# comma separated list of configs and merges them, so the loopback (or multi-host) config stays as
# it is. With DOMAIN, the section covers that domain only: aben-gateway's ROS face, on another
# domain, stays open to ROS 2 nodes without credentials.
aben_security_uri() {
  local role="$1" domain="${2:-}"
  if ! aben_secure; then
    echo "$CYCLONEDDS_URI"
    return 0
  fi
  local dir p="$ABEN_SECURITY_PLUGINS"
  dir="$(aben_security_dir)"
  local open_tag="" close_tag=""
  [ -z "$domain" ] || { open_tag="<Domain Id=\"$domain\">"; close_tag="</Domain>"; }
  echo "$CYCLONEDDS_URI,$open_tag<Security>\
<Authentication>\
<Library path=\"$p/libdds_security_auth.so\" initFunction=\"init_authentication\" finalizeFunction=\"finalize_authentication\"/>\
<IdentityCA>file:$dir/ca.pem</IdentityCA>\
<IdentityCertificate>file:$dir/$role/cert.pem</IdentityCertificate>\
<PrivateKey>file:$dir/$role/key.pem</PrivateKey>\
</Authentication>\
<AccessControl>\
<Library path=\"$p/libdds_security_ac.so\" initFunction=\"init_access_control\" finalizeFunction=\"finalize_access_control\"/>\
<PermissionsCA>file:$dir/ca.pem</PermissionsCA>\
<Governance>file:$dir/governance.p7s</Governance>\
<Permissions>file:$dir/$role/permissions.p7s</Permissions>\
</AccessControl>\
<Cryptographic>\
<Library path=\"$p/libdds_security_crypto.so\" initFunction=\"init_crypto\" finalizeFunction=\"finalize_crypto\"/>\
</Cryptographic>\
</Security>$close_tag"
}
