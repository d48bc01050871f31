import sys

from gallopkit.cli import main

sys.exit(main())
