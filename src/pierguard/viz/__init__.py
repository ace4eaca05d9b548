"""Views a person can look at: interactive 3D HTML and static report figures."""
