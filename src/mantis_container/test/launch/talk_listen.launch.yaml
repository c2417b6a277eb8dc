# Talker and Listener of the container tests, exchanging 4 MB images. By default both are
# components of one container, so the listener receives the talker's object (zero-copy).
# The one line that moves the listener into a second process is the load_composable_node
# target (here an argument): listener_container:=/second
launch:
- arg: {name: listener_container, default: /first, description: "container of the listener"}
- node_container:
    pkg: mantis_container
    exec: mantis_container
    name: first
    composable_node:
    - pkg: mantis_container_test
      plugin: mantis_container_test::Talker
      name: talker
      param: [{name: size, value: 4194304}, {name: period_ms, value: 200}]
      extra_arg: [{name: use_intra_process_comms, value: "true"}]
- node_container: {pkg: mantis_container, exec: mantis_container, name: second}
- load_composable_node:
    target: $(arg listener_container)
    composable_node:
    - pkg: mantis_container_test
      plugin: mantis_container_test::Listener
      name: listener
      extra_arg: [{name: use_intra_process_comms, value: "true"}]
