from pathrev.cli import main

raise SystemExit(main())
