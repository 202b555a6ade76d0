"""Services: compose domain functions with storage for the API, the CLI and job kinds."""
