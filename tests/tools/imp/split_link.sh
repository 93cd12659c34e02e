# Sourced by the end-to-end tests: a PC–board link in miniature — two network namespaces joined
# by a veth pair, each end named after its namespace — and the Cyclone configuration of one side.
#
# split_link_up NS_A NS_B IP_A IP_B: builds the link (root and `ip netns` needed). Returns 0, or
#   1 with the reason in $split_why_not (nothing is left behind: split_link_down is safe to call).
# split_link_down NS_A NS_B: removes both namespaces (and so the veth pair).
# cyclone_xml INTERFACE PEER: a Cyclone configuration on INTERFACE only, no multicast, PEER as
#   the only unicast peer, participants announced every second (the deployment configuration of
#   docs/deployment.md), with a socket receive buffer that holds a few 1.5 MB camera frames (the
#   kernel default, 208 kB, drops the fragments of one in three on a veth link).
split_why_not=""
split_link_up() {
  local a="$1" b="$2" ip_a="$3" ip_b="$4"
  if [ "$(id -u)" -ne 0 ]; then
    split_why_not="not root"; return 1
  fi
  if ! command -v ip >/dev/null; then
    split_why_not="iproute2 'ip' not found"; return 1
  fi
  if ! ip netns add "$a" 2>/dev/null; then
    split_why_not="'ip netns add' failed"; return 1
  fi
  if ip netns add "$b" && ip link add "$a" type veth peer name "$b" &&
     ip link set "$a" netns "$a" && ip link set "$b" netns "$b" &&
     ip -n "$a" addr add "$ip_a/24" dev "$a" && ip -n "$b" addr add "$ip_b/24" dev "$b" &&
     ip -n "$a" link set "$a" up && ip -n "$b" link set "$b" up &&
     ip -n "$a" link set lo up && ip -n "$b" link set lo up; then
    return 0
  fi
  split_why_not="the veth link between two namespaces could not be built"
  split_link_down "$a" "$b"
  return 1
}
split_link_down() {
  ip netns del "$1" 2>/dev/null; ip netns del "$2" 2>/dev/null
  return 0
}
cyclone_xml() {
  cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any">
  <General><Interfaces><NetworkInterface name="$1" multicast="false"/></Interfaces>
    <AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize></General>
  <Discovery><ParticipantIndex>auto</ParticipantIndex>
    <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex><SPDPInterval>1s</SPDPInterval>
    <Peers><Peer Address="$2"/></Peers></Discovery>
  <Sizing><ReceiveBufferSize>4MiB</ReceiveBufferSize></Sizing>
  <Internal><SocketReceiveBufferSize min="4MB"/></Internal>
</Domain></CycloneDDS>
XML
}
