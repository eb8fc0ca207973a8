# expect: must be a mapping of scenario keys, got a list of 2
- name: bad_example
- steps: 3
