echo demo: nothing yet
