"""A study's parameters: the validated schema, the YAML 1.2 reader, overrides by dotted keys,
coefficient tables and the study file. Error messages are one line naming the key."""
