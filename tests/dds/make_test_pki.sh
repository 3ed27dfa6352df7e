#!/usr/bin/env bash
# A throwaway DDS Security PKI for tests (and for trying dds.security by hand):
#   make_test_pki.sh DIR DOMAIN_ID
# DIR/          identity CA, permissions CA, identities "daemon" and "operator" signed by them,
#               governance and permissions (both identities, domain DOMAIN_ID) signed with
#               `openssl smime -sign`.
# DIR/rogue/    a second, unrelated PKI of the same shape with one identity, "intruder".
# Keys are EC prime256v1 and unencrypted: nothing here is for production.
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: make_test_pki.sh DIR DOMAIN_ID" >&2
  exit 2
fi
dir=$1
domain=$2
command -v openssl >/dev/null || { echo "make_test_pki.sh: openssl not found (scripts/install-deps installs it)" >&2; exit 1; }

not_before=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d '+10 years' +%Y-%m-%dT%H:%M:%S)

# ca DIR NAME CN: self-signed CA certificate DIR/NAME.pem and key DIR/NAME_key.pem
ca() {
  openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 3650 \
    -keyout "$1/$2_key.pem" -out "$1/$2.pem" -subj "/C=NL/O=valved test/CN=$3" 2>/dev/null
}

# identity DIR NAME CA: key DIR/NAME_key.pem and certificate DIR/NAME_cert.pem signed by DIR/CA
identity() {
  openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
    -keyout "$1/$2_key.pem" -out "$1/$2.csr" -subj "/C=NL/O=valved test/CN=valved $2" 2>/dev/null
  openssl x509 -req -days 3650 -in "$1/$2.csr" -CA "$1/$3.pem" -CAkey "$1/$3_key.pem" \
    -CAcreateserial -out "$1/$2_cert.pem" 2>/dev/null
  rm -f "$1/$2.csr"
}

subject() {
  openssl x509 -noout -subject -nameopt RFC2253 -in "$1" | sed 's/^subject=//'
}

# documents DIR NAME...: DIR/governance.p7s, and DIR/permissions.p7s granting every NAME
documents() {
  local d=$1
  shift
  cat >"$d/governance.xml" <<GOV
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="https://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$domain</min><max>$domain</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
GOV
  {
    cat <<HEAD
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="https://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
HEAD
    for name in "$@"; do
      cat <<GRANT
    <grant name="$name">
      <subject_name>$(subject "$d/${name}_cert.pem")</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>$domain</min><max>$domain</max></id_range></domains>
        <publish><topics><topic>*</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
GRANT
    done
    echo "  </permissions>"
    echo "</dds>"
  } >"$d/permissions.xml"
  for doc in governance permissions; do
    openssl smime -sign -text -in "$d/$doc.xml" -out "$d/$doc.p7s" \
      -signer "$d/permissions_ca.pem" -inkey "$d/permissions_ca_key.pem"
  done
}

mkdir -p "$dir/rogue"
ca "$dir" identity_ca "valved test identity CA"
ca "$dir" permissions_ca "valved test permissions CA"
identity "$dir" daemon identity_ca
identity "$dir" operator identity_ca
documents "$dir" daemon operator

ca "$dir/rogue" identity_ca "valved test identity CA"  # same name, different key
ca "$dir/rogue" permissions_ca "valved test permissions CA"
identity "$dir/rogue" intruder identity_ca
documents "$dir/rogue" intruder
