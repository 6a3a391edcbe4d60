<?xml version="1.0" encoding="UTF-8"?>
<!-- Loopback-only Cyclone DDS configuration (any domain id): every packet stays on 127.0.0.1.
     Only the loopback interface, no multicast (discovery by unicast to the peer 127.0.0.1, which
     needs participant indices), SO_DONTROUTE on the sockets. Use it as
       CYCLONEDDS_URI=file:///path/to/port/dds/cyclonedds-loopback.xml
     mf::dds::loopback_config(domain_id) produces the same for one domain id. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
    </General>
    <Discovery>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
