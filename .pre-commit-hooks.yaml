# pre-commit hook for repositories of pcprint designs: the design-rule check (spec rules).
- id: pcprint-check
  name: pcprint design-rule check
  entry: pcprint check --no-mesh
  language: python
  # designs/ by default (override `files:` in your .pre-commit-config.yaml): a pattern of
  # every YAML file would also feed CI workflows and configs to the check (exit 2)
  files: (^|/)designs/.*\.ya?ml$
  description: Check pcprint layer specs against the printer's design rules (exit 1 on rule errors).
