# pre-commit hook for repositories of pcprint designs: the design-rule check (spec rules).
- id: pcprint-check
  name: pcprint design-rule check
  entry: pcprint check --no-mesh
  language: python
  files: \.ya?ml$
  description: Check pcprint layer specs against the printer's design rules (exit 1 on rule errors).
