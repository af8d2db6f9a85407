import sys

from mobman.cli import main

sys.exit(main())
