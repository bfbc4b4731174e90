<?xml version="1.0" encoding="UTF-8"?>
<!-- The graph's FastDDS transport on one host (vla_bringup.graph.dds_environment):
     UDPv4 on the loopback interface only, no shared memory. A process killed by SIGKILL
     while its shared-memory listener holds its port's interprocess mutex leaves that mutex
     locked, and every writer to the port then blocks in publish() for FastDDS' compiled
     1 s lock timeout (once per writer): one crashed node stalls its peers. Over UDP a dead
     reader costs its writers nothing. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>vla_udp_localhost</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="vla_udp_localhost_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>vla_udp_localhost</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
