from matchlab.cli import main

main()
