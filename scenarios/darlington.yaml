# The paper's car on the synthetic Darlington Raceway (anticlockwise, variable camber).
schema_version: 1
name: Darlington, paper car, curved surface
car: ../cars/nascar_cup.yaml
track: ../tracks/darlington.yaml
direction: forward
surface: curved
