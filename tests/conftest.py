import os

from motionforms import catalog

# Developers can point the tests at another catalog file (e.g. a fresh build).
if os.environ.get("MOTIONFORMS_CATALOG"):
    catalog.use(os.environ["MOTIONFORMS_CATALOG"])
