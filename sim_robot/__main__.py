from sim_robot.cli import main

raise SystemExit(main())
