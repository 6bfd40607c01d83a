# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The offline command line ``uw-dataset``."""
