{"case": "bring me a coke", "subtasks": 6}
