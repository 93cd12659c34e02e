<?xml version="1.0" encoding="UTF-8"?>
<!--
  Deployment configuration of the control board (imp-target) on the dedicated PC–board Ethernet link
  (docs/deployment.md). Edit the two marked values for your machines:
    NetworkInterface name  this machine's interface on the link (eth0 here, address 192.168.50.2/24)
    Peer Address           the host PC's address on the link (192.168.50.1 here)
  Unicast discovery to that one peer, no multicast, nothing on any other interface.
  Use it with:  CYCLONEDDS_URI=file:///path/to/cyclonedds-board.xml
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="eth0" priority="default" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <!-- Announce each participant every second. With Cyclone's default (8 s apart in a trace
           here, against a 10 s lease) one announcement lost in a 2 s outage let the lease of a
           participant with readers only (imp host's camera reader) run out, and the peer sent it
           nothing until the next one, 6 s after the link was back (docs/deployment.md). -->
      <SPDPInterval>1s</SPDPInterval>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="192.168.50.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
