<?xml version="1.0" encoding="UTF-8"?>
<!--
  The configuration every imp process, test and tool uses unless a user names another:
  loopback only, unicast discovery to localhost, no multicast. Safe on a shared network.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" priority="default" multicast="false"/>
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
      <MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
