"""Example policy package (docs/configuration.md, "A touch policy of your own"): copy it next to your config and add
``policy_packages: [mypolicies]`` and ``top_first`` to ``policies``."""
