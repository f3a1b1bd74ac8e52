#!/usr/bin/env bash
# Makes the DDS Security credentials of one aben deployment (docs/security.md):
#   DIR/ca.pem, DIR/ca.key        the deployment CA (identity CA and permissions CA in one);
#                                 ca.key signs everything below and never leaves this host
#   DIR/governance.xml, .p7s      the domain's rules, signed: only authenticated participants
#                                 join; discovery, liveliness and topic data protected
#   DIR/<role>/cert.pem, key.pem  one identity per role (capture encoder decoder metrics inspect),
#                                 subject "CN=aben-<role>,O=aben", signed by the CA
#   DIR/<role>/permissions.xml, .p7s   what that role may publish and subscribe, signed
#
#   DIR/roles.txt                 the role table the permissions were made from
#
#   bash launch_scripts/make_security.sh DIR [--days N] [--protection ENCRYPT|SIGN|NONE] [--force]
#   bash launch_scripts/make_security.sh DIR --update-permissions [--days N]
#   bash launch_scripts/make_security.sh --print-roles
#
# --protection sets the governance's discovery, liveliness, metadata and data protection
# (default ENCRYPT: AES-GCM with per-endpoint keys; SIGN: authenticated but readable; NONE:
# access control only). --days: validity of the certificates and permissions (default 365).
# --force replaces what DIR already holds (by default an existing deployment is never touched:
# a new CA would lock out every host that holds the old one). --update-permissions re-signs only
# the permissions (with DIR/ca.key, from this script's role table), for when the topics a role
# reads or writes changed: CA, identities and governance stay. --print-roles prints the table.
set -euo pipefail

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2; exit 2; }
DIR="" DAYS=365 PROTECTION=ENCRYPT FORCE=0 UPDATE=0 PRINT=0
while [ $# -gt 0 ]; do
  case "$1" in
    --days) DAYS="${2:?--days needs a number}"; shift 2;;
    --protection) PROTECTION="${2:?--protection needs ENCRYPT, SIGN or NONE}"; shift 2;;
    --force) FORCE=1; shift;;
    --update-permissions) UPDATE=1; shift;;
    --print-roles) PRINT=1; shift;;
    -h|--help) usage;;
    -*) echo "make_security.sh: unknown option '$1'" >&2; usage;;
    *) [ -z "$DIR" ] || { echo "make_security.sh: one DIR only (got '$DIR' and '$1')" >&2; exit 2; }
       DIR="$1"; shift;;
  esac
done
# The roles and their topics (common/dds/topics.hpp; who reads what: docs/security.md). Every
# component writes its heartbeat on aben/component_status; the capture reads the instructions
# to keep its window of unanswered queries. aben-inspect only observes: it
# publishes nothing (a replay with `aben-inspect play` runs under the identity of the role
# that owns the recorded topics, e.g. capture for queries and run markers). aben-gateway's
# native side writes queries and reads the answers; its ROS face is on a domain of its own,
# outside DDS Security (docs/ros2.md).
ROLES=(capture encoder decoder metrics inspect gateway)
declare -A PUBLISH=(
  [capture]="aben/fetch_query aben/run_control aben/component_status"
  [encoder]="aben/encoded_features aben/component_status"
  [decoder]="aben/instruction aben/component_status"
  [metrics]="aben/metric_report aben/component_status"
  [inspect]=""
  [gateway]="aben/fetch_query aben/component_status"
)
declare -A SUBSCRIBE=(
  [capture]="aben/component_status aben/instruction"
  [encoder]="aben/fetch_query aben/encoded_features aben/component_status"
  [decoder]="aben/encoded_features aben/instruction aben/component_status"
  [metrics]="aben/fetch_query aben/instruction aben/run_control aben/component_status"
  [inspect]="aben/*"
  [gateway]="aben/instruction aben/component_status"
)

# One line per role: "role publish: ... subscribe: ...".
print_roles() {
  local role
  for role in "${ROLES[@]}"; do echo "$role publish: ${PUBLISH[$role]} subscribe: ${SUBSCRIBE[$role]}"; done
}
if [ "$PRINT" = 1 ]; then print_roles; exit 0; fi

[ -n "$DIR" ] || { echo "make_security.sh: the output folder DIR is missing" >&2; usage; }
[[ $DAYS =~ ^[1-9][0-9]{0,4}$ ]] || { echo "make_security.sh: --days must be a whole number of days from 1 to 99999, not '$DAYS'" >&2; exit 2; }
case "$PROTECTION" in ENCRYPT|SIGN|NONE) ;;
  *) echo "make_security.sh: --protection must be ENCRYPT, SIGN or NONE, not '$PROTECTION'" >&2; exit 2;; esac
command -v openssl >/dev/null || { echo "make_security.sh: openssl is not installed (apt-get install openssl)" >&2; exit 1; }
if [ "$UPDATE" = 1 ]; then
  for f in "$DIR/ca.pem" "$DIR/ca.key"; do
    [ -r "$f" ] || { echo "make_security.sh: --update-permissions needs $f (the CA that signed the deployment)" >&2; exit 1; }
  done
elif [ -e "$DIR/ca.pem" ] && [ "$FORCE" != 1 ]; then
  echo "make_security.sh: $DIR already holds a deployment CA (ca.pem); keeping it. Use another DIR, or --force to replace it (every host must then get the new files)" >&2
  exit 1
fi

mkdir -p "$DIR"
DIR="$(cd "$DIR" && pwd)"
umask 077  # private keys: owner only
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

# The domain ids every document covers: all of them (0-230, the most Cyclone accepts here).
DOMAINS='<domains><id_range><min>0</min><max>230</max></id_range></domains>'
# An hour back: a host whose clock lags a little still accepts the permissions.
NOT_BEFORE="$(date -u -d "-1 hour" +%Y-%m-%dT%H:%M:%S)"
NOT_AFTER="$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)"

openssl_q() { openssl "$@" 2>"$TMP/openssl.err" || { echo "make_security.sh: openssl $1 failed:" >&2; cat "$TMP/openssl.err" >&2; exit 1; }; }

# S/MIME signature by the CA, the form DDS Security reads governance and permissions in.
sign() { openssl_q smime -sign -text -in "$1" -out "$2" -signer "$DIR/ca.pem" -inkey "$DIR/ca.key"; }

# The CA: EC prime256v1 (one of the two key types Cyclone's authentication plugin accepts).
make_ca_and_governance() {
openssl_q genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$DIR/ca.key"
openssl_q req -x509 -new -key "$DIR/ca.key" -sha256 -days "$DAYS" -subj "/O=aben/CN=aben deployment CA" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" -out "$DIR/ca.pem"

cat >"$DIR/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- aben governance: made by launch_scripts/make_security.sh (protection $PROTECTION). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $DOMAINS
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>$PROTECTION</discovery_protection_kind>
      <liveliness_protection_kind>$PROTECTION</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$PROTECTION</metadata_protection_kind>
          <data_protection_kind>$PROTECTION</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign "$DIR/governance.xml" "$DIR/governance.p7s"
}

# <topics> of a rule, or nothing when the role has none.
topics_xml() {
  local kind="$1" t out=""
  shift
  [ $# -gt 0 ] || return 0
  for t in "$@"; do out+="<topic>$t</topic>"; done
  # Partitions are random per run: any partition name.
  echo "        <$kind><topics>$out</topics><partitions><partition>*</partition></partitions></$kind>"
}

make_identity() {  # make_identity ROLE: key and CA-signed certificate
  local d="$DIR/$1"
  mkdir -p "$d"
  openssl_q genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$d/key.pem"
  openssl_q req -new -key "$d/key.pem" -subj "/O=aben/CN=aben-$1" -out "$TMP/$1.csr"
  openssl_q x509 -req -in "$TMP/$1.csr" -CA "$DIR/ca.pem" -CAkey "$DIR/ca.key" -set_serial "0x$(openssl rand -hex 8)" \
    -sha256 -days "$DAYS" -out "$d/cert.pem"
}

make_permissions() {  # make_permissions ROLE: the role's grant, signed
  local role="$1" d="$DIR/$1"
  mkdir -p "$d"
  # shellcheck disable=SC2086  # the topic lists split on spaces
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- aben permissions of the $role role: made by launch_scripts/make_security.sh. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="aben-$role">
      <subject_name>CN=aben-$role,O=aben</subject_name>
      <validity><not_before>$NOT_BEFORE</not_before><not_after>$NOT_AFTER</not_after></validity>
      <allow_rule>
        $DOMAINS
EOF
    topics_xml publish ${PUBLISH[$role]}
    topics_xml subscribe ${SUBSCRIBE[$role]}
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$d/permissions.xml"
  sign "$d/permissions.xml" "$d/permissions.p7s"
}

if [ "$UPDATE" = 0 ]; then
  make_ca_and_governance
  for role in "${ROLES[@]}"; do make_identity "$role"; done
fi
for role in "${ROLES[@]}"; do make_permissions "$role"; done
print_roles >"$DIR/roles.txt"
chmod 644 "$DIR"/*.pem "$DIR"/*.xml "$DIR"/*.p7s "$DIR"/roles.txt "$DIR"/*/permissions.*
chmod 644 "$DIR"/*/cert.pem 2>/dev/null || true  # (--update-permissions: only the roles present)
if [ "$UPDATE" = 1 ]; then
  echo "make_security.sh: permissions of ${ROLES[*]} re-signed in $DIR (valid $DAYS days); copy each role's permissions.p7s to the hosts that run it"
else
  echo "make_security.sh: deployment CA, governance ($PROTECTION) and identities of ${ROLES[*]} in $DIR (valid $DAYS days)"
fi
