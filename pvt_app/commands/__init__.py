"""The `pvt` commands by area; each module adds its commands to the parser."""
