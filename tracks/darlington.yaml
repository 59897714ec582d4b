# Placeholder: the synthetic Darlington Raceway lands with issue [B].
schema_version: 1
name: Darlington Raceway (synthetic)
