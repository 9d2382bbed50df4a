#!/usr/bin/env bash
# Makes a test public-key infrastructure for the snapplan service's DDS Security
# (docs/security.md): one certificate authority (for identities and permissions alike),
# a key and a signed certificate per identity, the governance and permissions documents
# signed by the CA, and per identity a Cyclone DDS configuration (loopback-only, with its
# security) to use as CYCLONEDDS_URI.
#
#   scripts/make-security.sh OUT NAME:ROLE...   ROLE: server, client, ros-client or observer
#   e.g. scripts/make-security.sh /tmp/pki server:server alice:client eve:observer
#
# The grants are idl/security/grant-ROLE.xml with the identity's name and subject; the
# governance is idl/security/governance.xml (installed: both beside this script). For tests and trials: the CA key sits in OUT
# unencrypted. A deployment keeps its CAs offline and may use separate identity and
# permissions CAs.
set -euo pipefail

usage() { echo "usage: $0 OUT NAME:ROLE... (ROLE: server, client, ros-client or observer)" >&2; exit 2; }
[ $# -ge 2 ] || usage
out=$1; shift
# The templates: beside the script when installed (share/snapplan/security), else the
# repository's idl/security.
here=$(cd "$(dirname "$0")" && pwd)
templates=$here
[ -f "$templates/governance.xml" ] || templates=$here/../idl/security
[ -f "$templates/governance.xml" ] || { echo "$0: no templates in $templates" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)
subject_of() { echo "CN=$1,O=snapplan test"; }   # the form the permissions document uses

# The certificate authority (EC P-256 keys throughout: fast handshakes).
if [ ! -f "$out/ca.pem" ]; then
  openssl ecparam -name prime256v1 -genkey -noout -out "$out/ca.key" 2>/dev/null
  openssl req -x509 -new -key "$out/ca.key" -sha256 -days 3650 -subj "/O=snapplan test/CN=snapplan test CA" \
    -out "$out/ca.pem"
fi

grants=""
for identity in "$@"; do
  name=${identity%%:*}
  role=${identity#*:}
  [[ $name =~ ^[A-Za-z0-9_.-]+$ ]] || { echo "$0: identity name '$name': letters, digits, _ . - only" >&2; exit 2; }
  [ -f "$templates/grant-$role.xml" ] || { echo "$0: $identity: unknown role '$role'" >&2; usage; }
  openssl ecparam -name prime256v1 -genkey -noout -out "$out/$name.key" 2>/dev/null
  openssl req -new -key "$out/$name.key" -subj "/O=snapplan test/CN=$name" -out "$out/$name.csr"
  openssl x509 -req -in "$out/$name.csr" -CA "$out/ca.pem" -CAkey "$out/ca.key" -CAcreateserial -sha256 \
    -days 3650 -out "$out/$name.pem" 2>/dev/null
  rm "$out/$name.csr"
  grants+=$(sed -e "s|@NAME@|$name|g" -e "s|@SUBJECT@|$(subject_of "$name")|g" \
                -e "s|@NOT_BEFORE@|$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)|g" \
                -e "s|@NOT_AFTER@|$(date -u -d '+10 years' +%Y-%m-%dT%H:%M:%S)|g" "$templates/grant-$role.xml")
  grants+=$'\n'
  cat > "$out/$name.xml" <<XML
<CycloneDDS xmlns="https://cdds.io/config"><Domain id="any">
  <General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General>
  <Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
    <Peers><Peer address="127.0.0.1"/></Peers></Discovery>
  <Security>
    <Authentication><IdentityCertificate>file:$out/$name.pem</IdentityCertificate>
      <IdentityCA>file:$out/ca.pem</IdentityCA><PrivateKey>file:$out/$name.key</PrivateKey></Authentication>
    <AccessControl><PermissionsCA>file:$out/ca.pem</PermissionsCA><Governance>file:$out/governance.p7s</Governance>
      <Permissions>file:$out/permissions.p7s</Permissions></AccessControl>
  </Security>
</Domain></CycloneDDS>
XML
done

cat > "$out/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
$grants  </permissions>
</dds>
XML
cp "$templates/governance.xml" "$out/governance.xml"
for document in governance permissions; do
  openssl smime -sign -in "$out/$document.xml" -text -out "$out/$document.p7s" \
    -signer "$out/ca.pem" -inkey "$out/ca.key"
done
echo "$out: ca.pem, governance.p7s, permissions.p7s; per identity NAME.pem, NAME.key, NAME.xml ($*)"
