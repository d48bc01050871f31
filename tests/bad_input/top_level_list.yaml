# a list instead of a mapping
# expect: top_level_list\.yaml' must hold a mapping of the keys name, description, cable.*, not a list
- name: x
- cable: {}
