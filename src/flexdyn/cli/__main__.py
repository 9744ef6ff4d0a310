import sys

from flexdyn.cli import main

sys.exit(main())
