"""The checks: ``lint`` (a file's data on its own), ``sampling`` and ``validate`` (engine against engine over
seeded states), ``model_check`` (a user's M, C, g, tau against an engine), ``report`` (their rows, in text,
Markdown and JSON) and ``sweep`` (many robots on a pool of workers)."""
