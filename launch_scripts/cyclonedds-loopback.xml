<?xml version="1.0" encoding="UTF-8" ?>
<!-- Keeps all aben DDS traffic on this host: loopback interface, unicast discovery to
     127.0.0.1 only, and room for many participants (tests start dozens of processes).

     Large samples (640x480 rgb8 images, 921,600 bytes) travel in 62,000-byte fragments of
     65,500-byte messages (loopback's MTU is 64 KiB): 15 datagrams an image instead of 63 at
     Cyclone's 1,344-byte default. Measured 2026-12-18 on the 2-core AMD EPYC (AVX2),
     alternating runs: a burst of 500 images (aben-demo-pub/-sub) took 0.60-0.77 s instead of
     0.76-1.08 s, with 25-35% less CPU on both sides, and the image's hop in the pipeline
     (pipeline_bench, hops option) 3.2-3.5 ms instead of 4.6-4.8 ms (docs/performance.md). (An
     earlier measurement, before the capture's flow-control window, had found the default
     fragments faster.) The socket receive buffer and the writer-history watermark stay
     Cyclone's: a 4 MiB buffer plus a 4 MiB WhcHigh made bursts overflow the receiver.
     Memory is bounded by the application, not by reader resource limits (a full reader
     can stall a reliable writer in Cyclone 0.10): the capture keeps at most its window option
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
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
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
