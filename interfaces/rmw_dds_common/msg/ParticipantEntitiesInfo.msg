# Nodes hosted by one DDS participant (ros_discovery_info).
Gid gid
NodeEntitiesInfo[] node_entities_info_seq
