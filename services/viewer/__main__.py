import sys

from services.viewer.main import main

sys.exit(main())
