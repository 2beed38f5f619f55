# fusion
