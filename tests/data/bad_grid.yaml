name: bad
protocols: [multifaceted]
reps: 1
cels: []
