cores: 2
printshellcmds: true
rerun-incomplete: true
