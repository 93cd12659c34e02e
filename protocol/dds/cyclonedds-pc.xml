<?xml version="1.0" encoding="UTF-8"?>
<!--
  Deployment configuration of the host PC (imp host, imp sim) on the dedicated PC–board Ethernet link
  (docs/deployment.md). Edit the two marked values for your machines:
    NetworkInterface name  this machine's interface on the link (enp3s0 here, address 192.168.50.1/24)
    Peer Address           the control board's address on the link (192.168.50.2 here)
  Unicast discovery to that one peer, no multicast, nothing on any other interface.
  Use it with:  CYCLONEDDS_URI=file:///path/to/cyclonedds-pc.xml
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="enp3s0" priority="default" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Sizing>
      <!-- Room for two camera frames (1.5 MB each): with Cyclone's default 1 MiB a frame does not
           fit one receive buffer and its delivery took 4-7 ms instead of 1 (docs/latency.md). -->
      <ReceiveBufferSize>4MiB</ReceiveBufferSize>
    </Sizing>
    <Discovery>
      <!-- Announce each participant every second. With Cyclone's default (8 s apart in a trace
           here, against a 10 s lease) one announcement lost in a 2 s outage let the lease of a
           participant with readers only (imp host's camera reader) run out, and the peer sent it
           nothing until the next one, 6 s after the link was back (docs/deployment.md). -->
      <SPDPInterval>1s</SPDPInterval>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="192.168.50.2"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
