# pre-commit hook (https://pre-commit.com) shipped by this repository: `dynval lint` on the URDF files of a
# commit; it fails the commit on a lint error (a negative mass, an indefinite inertia, ...). README: "In your CI".
- id: dynval-lint
  name: dynval lint (URDF inertial data and structure)
  entry: dynval lint
  language: python
  files: \.urdf$
  types: [file]
