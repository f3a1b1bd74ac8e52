<?xml version="1.0" encoding="UTF-8" ?>
<!-- Template: aben over several hosts without multicast (unicast discovery to a list of
     peers). Copy it per host and replace
       @SELF@            this host's address on the network the hosts share (e.g. 10.0.0.1)
       @PEER1@, @PEER2@  the address of every host of the deployment, this one included
                         (add one <Peer> per host)
     then point every aben process of that host at it:
       export CYCLONEDDS_URI=file:///path/to/cyclonedds-<host>.xml
     and give every process of one deployment the same --domain and --partition
     (launch_scripts/distributed_eval.sh: ROLE=coordinator on one host, ROLE=workers on the
     others). tests/pipeline/namespaces_test.cpp fills this template for two network
     namespaces joined by a veth pair.

     Discovery: SPDP goes to the peers' unicast ports, for participant indices 0..
     MaxAutoParticipantIndex on each (keep it above the number of aben processes per host).
     Data: unicast to the address each participant advertises (@SELF@). A participant that
     dies unannounced (SIGKILL, power loss) is dropped after LeaseDuration: short enough that
     writers stop waiting for it soon, long enough for a loaded host to renew it. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="@SELF@"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <LeaseDuration>5s</LeaseDuration>
      <Peers>
        <Peer address="@PEER1@"/>
        <Peer address="@PEER2@"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
