#!/usr/bin/env bash
# A self-signed TLS certificate for headcastd, valid for localhost and 127.0.0.1 and for
# any extra names given (host names or IP addresses), so clients can check the daemon's
# identity by any of the addresses they use:
#
#   scripts/make-cert.sh [--out DIR] [--days N] [NAME...]
#   scripts/make-cert.sh --out /etc/headcast kiosk.local 192.168.1.20
#
# Writes DIR/cert.pem and DIR/key.pem (default DIR: out/tls; key mode 600). Then:
#   headcastd --tls-cert DIR/cert.pem --tls-key DIR/key.pem --listen 0.0.0.0:50051
#   headcast stats kiosk.local:50051 --tls-ca DIR/cert.pem
set -euo pipefail
out=out/tls
days=365
names=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=${2:?--out needs a folder}; shift 2 ;;
    --days) days=${2:?--days needs a number}; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "make-cert.sh: unknown option '$1' (--out DIR, --days N, then names)" >&2; exit 2 ;;
    *) names+=("$1"); shift ;;
  esac
done
command -v openssl >/dev/null || { echo "make-cert.sh: needs openssl (apt-get install openssl)" >&2; exit 1; }

san="DNS:localhost,IP:127.0.0.1,IP:::1"
for n in "${names[@]}"; do
  if [[ "$n" =~ ^[0-9.]+$ || "$n" == *:* ]]; then san+=",IP:$n"; else san+=",DNS:$n"; fi
done
cn=${names[0]:-localhost}

mkdir -p "$out"
umask 077
openssl req -x509 -newkey rsa:2048 -nodes -sha256 -days "$days" -subj "/CN=$cn" \
  -addext "subjectAltName=$san" -addext "basicConstraints=critical,CA:TRUE" \
  -keyout "$out/key.pem" -out "$out/cert.pem" 2>/dev/null
chmod 644 "$out/cert.pem"
echo "wrote $out/cert.pem and $out/key.pem (subjectAltName $san, $days days)"
