#!/usr/bin/env bash
# make-security.sh OUT_DIR [DOMAIN_MIN DOMAIN_MAX]: a throw-away DDS Security setup for tests and
# trials on one machine (docs/transport.md, "Secure profile", says what production does instead).
#
# Makes, with openssl, fresh keys on every run (nothing here is secret or committed):
#   OUT_DIR/ca/              ca.key, ca.pem: one test CA, both identity CA and permissions CA
#   OUT_DIR/<who>/           for who in node, replay, record, denied, bench(-peer), one directory that
#                            `--security OUT_DIR/<who>` takes:
#       identity_ca.pem      the CA that signs identities (copy of ca/ca.pem)
#       permissions_ca.pem   the CA that signs governance and permissions (the same CA here)
#       governance.p7s       signed governance: unauthenticated peers refused, join access
#                            control, RTPS messages, discovery, liveliness and the motionflow
#                            topics encrypted, read and write access control on every topic
#       identity.pem         the identity certificate (CN=motionflow-<who>), signed by the CA
#       identity_key.pem     its private key (EC P-256, unencrypted, mode 0600)
#       permissions.p7s      signed permissions of this identity:
#         node    subscribes rt/*motionflow/hand, publishes .../intention, plan, status
#         replay  publishes rt/*motionflow/hand, subscribes .../intention, plan, status
#         record  subscribes .../intention, plan, status
#         denied  authenticated, subscribes everything, publishes nothing (no write on hand)
#         bench, bench-peer  publish and subscribe rt/motionflow/bench/* (the two sides of
#                 mf_dds_pingpong --security OUT_DIR)
#   OUT_DIR/denied-open/     the denied identity with a governance that has write access control
#                            off, so its process creates a hand writer anyway: stands for a
#                            tampered-with peer; the node must still refuse its samples.
# Domains DOMAIN_MIN..DOMAIN_MAX (default 0..230, the ids Cyclone DDS accepts) are covered by governance and permissions.
# Exit 0 and "make-security: wrote OUT_DIR" on success; 2 with a message on a bad argument or an
# openssl failure. Needs openssl (toolchains/setup.sh installs it). Takes about a second.
set -euo pipefail

usage() { echo "usage: make-security.sh OUT_DIR [DOMAIN_MIN DOMAIN_MAX]" >&2; exit 2; }
[ $# -eq 1 ] || [ $# -eq 3 ] || usage
OUT="$1"
DMIN="${2:-0}"
DMAX="${3:-230}"
[[ "$DMIN" =~ ^[0-9]+$ && "$DMAX" =~ ^[0-9]+$ && "$DMIN" -le "$DMAX" && "$DMAX" -le 230 ]] ||
  { echo "make-security.sh: domain range '$DMIN'..'$DMAX' is not 0 <= min <= max <= 230" >&2; exit 2; }
command -v openssl >/dev/null || { echo "make-security.sh: openssl not found (toolchains/setup.sh)" >&2; exit 2; }

trap 'echo "make-security.sh: failed at line $LINENO (openssl error above)" >&2; exit 2' ERR
umask 077
mkdir -p "$OUT/ca"
CA="$OUT/ca"
SUBJ_BASE="/C=XX/O=motionflow test"

# ---- the CA (self-signed, 10 years: a test CA lives in a build dir, not in a deployment) ----
openssl ecparam -name prime256v1 -genkey -noout -out "$CA/ca.key" 2>/dev/null
openssl req -new -x509 -key "$CA/ca.key" -sha256 -days 3650 -subj "$SUBJ_BASE/CN=motionflow test CA" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
  -out "$CA/ca.pem" 2>/dev/null

sign() {  # in.xml out.p7s: S/MIME, signed by the CA, clear text (what Cyclone's access control reads)
  openssl smime -sign -in "$1" -text -out "$2" -signer "$CA/ca.pem" -inkey "$CA/ca.key"
}

domains="<domains><id_range><min>$DMIN</min><max>$DMAX</max></id_range></domains>"

governance() {  # write_access_control(true|false) > governance.xml
  cat <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>$1</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
}
governance true >"$CA/governance.xml"
governance false >"$CA/governance-open.xml"
sign "$CA/governance.xml" "$CA/governance.p7s"
sign "$CA/governance-open.xml" "$CA/governance-open.p7s"

topics() {  # leaf... -> <topics> of rt/*motionflow/<leaf> (any ROS namespace)
  echo -n "<topics>"
  for t in "$@"; do echo -n "<topic>$t</topic>"; done
  echo -n "</topics>"
}
OUTPUTS=$(topics 'rt/*motionflow/intention' 'rt/*motionflow/plan' 'rt/*motionflow/status')
HAND=$(topics 'rt/*motionflow/hand')
ALL=$(topics '*')

permissions() {  # cn publish_topics subscribe_topics > permissions.xml
  local pub="" sub=""
  [ -n "$2" ] && pub="<publish>$2</publish>"
  [ -n "$3" ] && sub="<subscribe>$3</subscribe>"
  cat <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$1">
      <subject_name>CN=$1,O=motionflow test,C=XX</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2120-01-01T00:00:00</not_after></validity>
      <allow_rule>
        $domains
        $pub
        $sub
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
}

identity() {  # who publish subscribe [governance-name]
  local who="$1" dir="$OUT/$1" cn="motionflow-${1%-open}"
  mkdir -p "$dir"
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/identity_key.pem" 2>/dev/null
  openssl req -new -key "$dir/identity_key.pem" -subj "$SUBJ_BASE/CN=$cn" -out "$dir/identity.csr" 2>/dev/null
  openssl x509 -req -in "$dir/identity.csr" -CA "$CA/ca.pem" -CAkey "$CA/ca.key" -CAcreateserial -sha256 \
    -days 3650 -out "$dir/identity.pem" 2>/dev/null
  rm -f "$dir/identity.csr"
  cp "$CA/ca.pem" "$dir/identity_ca.pem"
  cp "$CA/ca.pem" "$dir/permissions_ca.pem"
  cp "$CA/${4:-governance}.p7s" "$dir/governance.p7s"
  permissions "$cn" "$2" "$3" >"$dir/permissions.xml"
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
}
identity node "$OUTPUTS" "$HAND"
identity replay "$HAND" "$OUTPUTS"
identity record "" "$OUTPUTS"
identity denied "" "$ALL"
identity denied-open "" "$ALL" governance-open
for b in bench bench-peer; do identity $b "$(topics 'rt/motionflow/bench/*')" "$(topics 'rt/motionflow/bench/*')"; done
chmod -R go-rwx "$OUT"
echo "make-security: wrote $OUT"
