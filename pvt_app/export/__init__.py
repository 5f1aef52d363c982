"""Plans out of pvt: the file formats, and the register plugins add formats to."""
