<?xml version="1.0" encoding="UTF-8" ?>
<!-- Keeps all aben DDS traffic on this host: loopback interface, unicast discovery to
     127.0.0.1 only, and room for many participants (tests start dozens of processes).

     Large samples (640x480 rgb8 images, 921,600 bytes) use Cyclone's transport defaults
     on purpose: 14,720-byte messages of 1,344-byte fragments, a 1 MiB socket receive
     buffer request (2 MiB granted on Linux) and a 500 KiB writer-history high watermark.
     Measured on the 2-core dev machine (500 images, aben-demo-pub/-sub, alternating
     runs), the defaults were the fastest and cheapest: ~1 s and 0.4-0.6 s CPU per
     process, against 2-13 s with a 4 MiB socket buffer plus a 4 MiB WhcHigh (bursts
     overflow the receiver and cost retransmissions) and 2-5 s with 62 KB fragments.
     Memory is bounded by the application, not by reader resource limits (a full reader
     can stall a reliable writer in Cyclone 0.10): the capture keeps at most its --window
     of queries unanswered (docs/reliability.md, "Flow control").

     The components build this file in (common/dds/builtin_config.hpp.in) and use it when
     CYCLONEDDS_URI is not set. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
