from vicdata.cli import main

main()
