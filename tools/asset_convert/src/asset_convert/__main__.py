"""`python -m asset_convert` is `asset-convert`."""

import sys

from asset_convert.cli import main

sys.exit(main())
