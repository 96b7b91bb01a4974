# docs target added by the docs work
